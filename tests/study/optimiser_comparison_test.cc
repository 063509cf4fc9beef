// The optimiser study's comparison (CompareOptimisers, OptimiserTable, OptimiserFigure) on a
// hand-made study document: two looks × one local model × two optimisers, whose verdict and
// figures are worked out by hand in the comments.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "core/json.h"
#include "corpora/study/optimiser_study.h"

namespace plavis::study {
namespace {

// A mean of a few medians written with one decimal.
constexpr double kMeanOfMedians = 1e-12;

using Json = core::Json;

/// A pooled sentence track of SummariseSentences with the keys the comparison reads.
Json SentenceTrack(double median, double fps, double evals) {
  return {{"frames", {{"rms_mm", {{"median", median}, {"p90", median + 1}, {"max", median + 2}}}}},
          {"evals_per_frame", {{"mean", evals}, {"median", evals}, {"p95", evals}}},
          {"frames_per_second", fps},
          {"frames_at_budget", 0}};
}

/// A viseme track of SummariseVisemeEvaluation.
Json VisemeTrack(double median) {
  return {{"rms_mm", {{"median", median}, {"p90", median}, {"max", median}}},
          {"evals_per_frame", {{"mean", 100}, {"median", 100}}}};
}

/// beads: LM better by 0.2 mm (1.4 against 1.6) and faster; teleconference: LM loses the track
/// (4.0 against 1.0 mm, one sentence of two above 3 mm). Mean of the medians: NM (1.6 + 1.0)/2
/// = 1.3, LM (1.4 + 4.0)/2 = 2.7: Nelder-Mead wins on accuracy though each wins one cell.
Json Study() {
  const std::string nm = "la_lin-nelder-mead", lm = "la_lin-levenberg-marquardt";
  Json study;
  study["settings"]["tracks"] = {nm, lm};
  const struct {
    const char* look;
    double nm, lm, lm_sentence_2;
  } looks[] = {{"beads", 1.6, 1.4, 1.4}, {"teleconference", 1.0, 4.0, 2.5}};
  for (const auto& l : looks) {
    Json& s = study["sentences"][l.look];
    s["frames"] = 100;
    s["neutral"]["frames"]["rms_mm"]["median"] = 2.6;
    s["tracks"][nm] = SentenceTrack(l.nm, 50, 300);   // 20 ms per frame
    s["tracks"][lm] = SentenceTrack(l.lm, 62.5, 60);  // 16 ms per frame
    s["sentences"] = Json::array(
        {{{"tracks", {{nm, {{"rms_median_mm", l.nm}}}, {lm, {{"rms_median_mm", l.lm + 1.5}}}}}},
         {{"tracks",
           {{nm, {{"rms_median_mm", l.nm}}}, {lm, {{"rms_median_mm", l.lm_sentence_2}}}}}}});
    Json& v = study["visemes"][l.look];
    v["visemes"] = {"aba", "ibi"};
    v["neutral"]["rms_mm"]["median"] = 3.4;
    for (const char* protocol : {"known_pose", "estimated_pose"}) {
      v[protocol]["tracks"][nm] = VisemeTrack(0.5);
      v[protocol]["tracks"][lm] = VisemeTrack(0.6);
    }
  }
  return study;
}

TEST(CompareOptimisers, AccuracyFirstOverTheMeanOfTheCellsThenTime) {
  const Json c = CompareOptimisers(Study());
  // 2 looks × (sentences + 2 viseme protocols) × 2 optimisers.
  ASSERT_EQ(c["rows"].size(), 12u);
  const Json& first = c["rows"][0];
  EXPECT_EQ(first["look"], "beads");
  EXPECT_EQ(first["material"], "sentences");
  EXPECT_EQ(first["kind"], "la_lin");
  EXPECT_EQ(first["optimiser"], "nelder-mead");
  EXPECT_DOUBLE_EQ(first["ms_per_frame"].get<double>(), 20);  // 1000 / 50 frames/s
  EXPECT_DOUBLE_EQ(c["rows"][1]["ms_per_frame"].get<double>(), 16);
  EXPECT_TRUE(c["rows"][4]["ms_per_frame"].is_null());  // visemes: no time per frame
  ASSERT_EQ(c["cells"].size(), 2u);
  EXPECT_EQ(c["cells"][0]["winner"], "levenberg-marquardt");
  EXPECT_EQ(c["cells"][0]["decided_by"], "accuracy");
  EXPECT_EQ(c["cells"][1]["winner"], "nelder-mead");
  // Lost (> 3 mm): beads LM sentences at 2.9 and 1.4 → 0; teleconference LM at 5.5 and 2.5 → 1.
  EXPECT_EQ(c["cells"][0]["sentences_lost"]["levenberg-marquardt"], 0);
  EXPECT_EQ(c["cells"][1]["sentences_lost"]["levenberg-marquardt"], 1);
  EXPECT_EQ(c["cells"][1]["sentences_lost"]["nelder-mead"], 0);
  const Json& v = c["verdict"];
  EXPECT_EQ(v["winner"], "nelder-mead");
  EXPECT_EQ(v["decided_by"], "accuracy");
  EXPECT_NEAR(v["mean_rms_mm_median"]["nelder-mead"].get<double>(), 1.3, kMeanOfMedians);
  EXPECT_NEAR(v["mean_rms_mm_median"]["levenberg-marquardt"].get<double>(), 2.7, kMeanOfMedians);
  EXPECT_EQ(v["cells_won"]["levenberg-marquardt"], 1);
  EXPECT_EQ(v["default"], "nelder-mead");
  EXPECT_TRUE(v["default_kept"].get<bool>());

  // Equal accuracy (both 1.0 mm in both looks): the faster, Levenberg-Marquardt, wins by time.
  Json same = Study();
  for (const char* look : {"beads", "teleconference"})
    for (const char* t : {"la_lin-nelder-mead", "la_lin-levenberg-marquardt"})
      same["sentences"][look]["tracks"][t]["frames"]["rms_mm"]["median"] = 1.0;
  const Json w = CompareOptimisers(same)["verdict"];
  EXPECT_EQ(w["winner"], "levenberg-marquardt");
  EXPECT_EQ(w["decided_by"], "time");
  EXPECT_FALSE(w["default_kept"].get<bool>());
}

TEST(CompareOptimisers, WritesOneTableRowPerComparisonRowAndAFourPanelFigure) {
  const Json c = CompareOptimisers(Study());
  const std::string table = OptimiserTable(c);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 13);  // header + 12 rows
  EXPECT_NE(table.find("beads\tsentences\tla_lin\tnelder-mead\t100\t1.600\t2.600\t3.600\t2.600\t"
                       "300.0\t300.0\t20.00\t0\n"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("beads\tvisemes_known_pose\tla_lin\tlevenberg-marquardt\t2\t0.600"),
            std::string::npos);
  const std::string svg = OptimiserFigure(c);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  std::size_t panels = 0;
  for (auto at = svg.find("<svg x=\"0\""); at != std::string::npos;
       at = svg.find("<svg x=\"0\"", at + 1))
    ++panels;
  EXPECT_EQ(panels, 4u);
  EXPECT_NE(svg.find("Held-out visemes, pose known"), std::string::npos);
  EXPECT_NE(svg.find("neutral posture"), std::string::npos);
}

}  // namespace
}  // namespace plavis::study
