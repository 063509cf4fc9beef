// The comparison with the thesis on a hand-made study.json: each verdict follows from the
// numbers below and the thesis's statements (chapter 4).
#include <gtest/gtest.h>

#include "corpora/study/thesis_comparison.h"

namespace plavis::study {
namespace {

using Json = core::Json;

Json Row(const Json& comparison, const std::string& id) {
  for (const Json& r : comparison["rows"])
    if (r["id"] == id) return r;
  ADD_FAILURE() << "no row " << id;
  return nullptr;
}

/// Beads only: visemes (known pose) and three sentences.
Json Study() {
  const auto viseme = [](double median, std::vector<double> values, double below, double lip) {
    // RMS errors per parameter (σ): jaw2 and lar1 the worst, then lips4 (the thesis's 4.2).
    const Json params = {
        {"jaw1", 0.1}, {"lips1", 0.2}, {"lips4", 0.3}, {"jaw2", 0.5}, {"lar1", 0.4}};
    return Json{{"rms_mm", {{"median", median}}},
                {"parameter_rms_sigma", params},
                {"values", values},
                {"below_modelling", below},
                {"lip_rms_mm", {{"A", lip / 2}, {"B", lip}, {"Pi", 0.1}, {"Ps", 0.1}}}};
  };
  Json visemes = {{"tex_lin", viseme(0.6, {0.5, 0.6, 0.7}, 0.5, 0.9)},
                  {"tex_cst", viseme(0.8, {0.7, 0.8, 0.9}, 0.2, 1.2)},
                  {"la_lin", viseme(0.5, {0.4, 0.5, 0.9}, 2.0 / 3, 0.6)},
                  {"la_cst", viseme(0.9, {1.0, 0.9, 0.8}, 0.0, 2.0)}};
  const auto track = [](double centres, double frames, double lip, double evals, double fps,
                        int lost) {
    return Json{
        {"centres", {{"rms_mm", {{"median", centres}}}, {"lip_rms_mm", {{"A", lip}}}}},
        {"frames", {{"rms_mm", {{"median", frames}}}, {"lip_mm", {{"A", lip / 2}, {"B", lip}}}}},
        {"evals_per_frame", {{"mean", evals}}},
        {"frames_per_second", fps},
        {"frames_above_3mm", lost}};
  };
  Json tracks = {{"tex_lin", track(0.9, 0.95, 1.1, 350, 7.5, 0)},
                 {"tex_cst", track(1.2, 1.6, 1.5, 340, 10, 2)},
                 {"la_lin", track(1.1, 1.6, 1.0, 300, 60, 0)},
                 {"la_cst", track(2.5, 3.2, 3.0, 230, 70, 9)}};
  const auto row = [](double tl, double tc, double ll, double lc) {
    return Json{{"tracks",
                 {{"tex_lin", {{"centres_rms_median_mm", tl}}},
                  {"tex_cst", {{"centres_rms_median_mm", tc}}},
                  {"la_lin", {{"centres_rms_median_mm", ll}}},
                  {"la_cst", {{"centres_rms_median_mm", lc}}}}}};
  };
  Json sentences = {row(0.8, 1.0, 1.2, 2.0), row(0.9, 1.3, 1.0, 2.5), row(1.0, 1.4, 1.1, 2.6)};
  return {{"visemes", {{"beads", {{"known_pose", {{"tracks", visemes}}}}}}},
          {"sentences", {{"beads", {{"tracks", tracks}, {"sentences", sentences}}}}}};
}

TEST(ThesisComparison, AboutMeansWithinAFactorOfOneAndAHalf) {
  EXPECT_STREQ(AboutVerdict(2.9, 2.0), kAsThesis);  // ≤ 3.0
  EXPECT_STREQ(AboutVerdict(3.1, 2.0), kWorse);
  EXPECT_STREQ(AboutVerdict(1.0, 2.0), kBetter);        // < 4/3
  EXPECT_STREQ(AboutVerdict(0.8, 0.5, true), kBetter);  // a share above 0.75
  EXPECT_STREQ(AboutVerdict(0.2, 0.5, true), kWorse);   // below 1/3
}

TEST(ThesisComparison, SetsEachFigureBesideTheThesis) {
  const Json c = CompareWithThesis(Study());
  EXPECT_EQ(Row(c, "4.1-tex_lin-below")["verdict"], kAsThesis);       // half below
  EXPECT_EQ(Row(c, "4.1-la_lin-below")["verdict"], kAsThesis);        // 2/3 ≤ 0.75
  EXPECT_EQ(Row(c, "4.1-linear")["verdict"], kAsThesis);              // 0.6 < 0.8, 0.5 < 0.9
  EXPECT_EQ(Row(c, "4.2-la_lin")["verdict"], kBetter);                // worst lip 0.6 < 1 / 1.5
  EXPECT_EQ(Row(c, "4.2-tex_lin")["verdict"], kAsThesis);             // worst lip 0.9
  EXPECT_EQ(Row(c, "4.4-tex_lin")["verdict"], kAsThesis);             // 0.9 < 1 mm
  EXPECT_EQ(Row(c, "4.4-la_lin")["verdict"], kBetter);                // 1.1 < 2 / 1.5
  EXPECT_EQ(Row(c, "4.5-tex_lin")["verdict"], kAsThesis);             // 1.1 mm RMS
  EXPECT_EQ(Row(c, "4.4-harder-la_cst")["verdict"], kAsThesis);       // 2.5 > 0.9
  EXPECT_EQ(Row(c, "4.2.2.1-evals-tex_lin")["verdict"], kAsThesis);   // 350 of about 300
  EXPECT_EQ(Row(c, "4.4-speed-la_lin")["verdict"], kBetter);          // 60 frames/s
  EXPECT_EQ(Row(c, "4.2-parameters-tex_lin")["verdict"], kAsThesis);  // jaw2 0.5, lar1 0.4
  EXPECT_EQ(Row(c, "4.2-parameters-tex_lin")["measured"], "worst: jaw2 0.50 σ, lar1 0.40 σ");
  // No teleconference in this study.
  EXPECT_EQ(Row(c, "4.10")["verdict"], kNotStudied);
  EXPECT_EQ(Row(c, "4.10")["measured"], "—");
}

TEST(ThesisComparison, RanksAndSaysWhyAPairIsReversed) {
  const Json r = RankingJson(Study())["beads"];
  // At the centres: tex_lin 0.9 < la_lin 1.1 < tex_cst 1.2 < la_cst 2.5.
  const Json& centres = r["sentences_centres"];
  EXPECT_EQ(centres["measured"], (Json{"tex_lin", "la_lin", "tex_cst", "la_cst"}));
  EXPECT_FALSE(centres["reproduced"].get<bool>());
  const Json& pair = centres["pairs"][1];  // tex_cst < la_lin
  EXPECT_EQ(pair["better"], "tex_cst");
  EXPECT_FALSE(pair["reproduced"].get<bool>());
  // tex_cst better on 1 of 3 sentences (1.0 < 1.2; 1.3 > 1.0; 1.4 > 1.1).
  EXPECT_EQ(pair["wins"].get<int>(), 1);
  EXPECT_EQ(pair["of"].get<int>(), 3);
  EXPECT_EQ(pair["why"],
            "la_lin's median is 0.10 mm below tex_cst's; la_lin is better on 2 of 3 sentences: "
            "consistently reversed");
  EXPECT_TRUE(centres["pairs"][0]["reproduced"].get<bool>());
  EXPECT_EQ(centres["pairs"][0]["wins"].get<int>(), 3);
  // Visemes: la_lin 0.5 < tex_lin 0.6 < tex_cst 0.8 < la_cst 0.9; tex_cst never beats la_lin
  // (0.7 > 0.4, 0.8 > 0.5, 0.9 = 0.9 is no win); la_lin is better on 2 of 3.
  const Json& visemes = r["visemes"];
  EXPECT_EQ(visemes["measured"], (Json{"la_lin", "tex_lin", "tex_cst", "la_cst"}));
  EXPECT_EQ(visemes["pairs"][1]["wins"].get<int>(), 0);
  EXPECT_EQ(visemes["pairs"][1]["why"],
            "la_lin's median is 0.30 mm below tex_cst's; la_lin is better on 2 of 3 visemes: "
            "consistently reversed");
}

TEST(ThesisComparison, ChecksTheIssueTargets) {
  const Json t = TargetsJson(Study());
  const auto met = [&](const std::string& id) {
    for (const Json& x : t)
      if (x["id"] == id) return x["met"];
    return Json("missing");
  };
  EXPECT_EQ(met("tex_lin-median-beads"), true);  // 0.95 ≤ 1.0
  EXPECT_EQ(met("la_lin-median-beads"), false);  // 1.6 > 1.5
  EXPECT_EQ(met("tex_lin-lips-beads"), false);   // worst median |error| 1.1 > 1 mm
  EXPECT_EQ(met("tex_lin-lost-beads"), true);    // no frame above 3 mm
  EXPECT_TRUE(met("tex_lin-median-teleconference").is_null());
}

TEST(ThesisComparison, MarksWhatWasNotStudied) {
  // A teleconference-only study of tex_lin and la_lin (--looks teleconference --kinds ...).
  Json study = Study();
  study["visemes"]["teleconference"] = study["visemes"]["beads"];
  study["sentences"]["teleconference"] = study["sentences"]["beads"];
  study["visemes"].erase("beads");
  study["sentences"].erase("beads");
  for (const char* part : {"visemes", "sentences"}) {
    Json& t = part == std::string("visemes") ? study[part]["teleconference"]["known_pose"]["tracks"]
                                             : study[part]["teleconference"]["tracks"];
    t.erase("tex_cst");
    t.erase("la_cst");
  }
  const Json c = CompareWithThesis(study);
  EXPECT_EQ(Row(c, "4.4-tex_lin")["verdict"], kNotStudied);  // a beads figure
  EXPECT_EQ(Row(c, "4.10")["verdict"], kNotStudied);         // needs tex_cst
  // Fig. 4.8: lips4, jaw2, lar1 the three worst: here jaw2 0.5, lar1 0.4, lips4 0.3.
  EXPECT_EQ(Row(c, "4.8-parameters-la_lin")["verdict"], kAsThesis);
  // tex_lin (0.6) and la_lin (0.5) teleconference visemes beside the (absent) beads sentences.
  EXPECT_EQ(Row(c, "4.7-as-sentences-tex_lin")["verdict"], kNotStudied);
  // No pair of the thesis's teleconference ranking has both kinds: no pairs, not reproduced.
  EXPECT_TRUE(c["ranking"]["teleconference"]["visemes"]["pairs"].empty());
  EXPECT_FALSE(c["ranking"]["teleconference"]["visemes"]["reproduced"].get<bool>());
  EXPECT_EQ(c["ranking"]["teleconference"]["visemes"]["measured"], (Json{"la_lin", "tex_lin"}));
}

}  // namespace
}  // namespace plavis::study
