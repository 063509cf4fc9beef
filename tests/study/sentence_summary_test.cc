// The sentences pooled over a look, on two hand-made evaluation documents whose every pooled
// figure is worked out by hand below (R's quantile type 7 for p90 and p95).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "corpora/study/sentence_summary.h"

namespace plavis::study {
namespace {

// A type-7 quantile or an RMS by hand: one interpolation or one sqrt.
constexpr double kHandQuantile = 1e-12;
// The same among evaluation counts of hundreds.
constexpr double kHandQuantileAt670 = 1e-9;

using Json = core::Json;

/// An evaluation.json with only what the pooling reads: one track "tex_lin" whose lip width A
/// is off by `a_error` per frame (B, Pi, Ps exact), the truth's A at 50 mm.
Json Evaluation(const std::vector<double>& rms, const std::vector<double>& a_error,
                const std::vector<std::pair<int, bool>>& phones, const std::vector<double>& neutral,
                const std::vector<double>& modelling) {
  std::vector<double> truth_a(rms.size(), 50.0), track_a, zeros(rms.size(), 0.0);
  for (double e : a_error) track_a.push_back(50.0 + e);
  Json labels = {{"phones", Json::array()}};
  for (const auto& [frame, vowel] : phones)
    labels["phones"].push_back({{"frame", frame}, {"vowel", vowel}});
  return {{"truth", {{"per_frame", {{"A", truth_a}, {"B", zeros}, {"Pi", zeros}, {"Ps", zeros}}}}},
          {"neutral", {{"per_frame", {{"rms_mm", neutral}}}}},
          {"modelling", {{"values", modelling}}},
          {"labels", labels},
          {"tracks",
           {{"tex_lin",
             {{"per_frame",
               {{"rms_mm", rms}, {"A", track_a}, {"B", zeros}, {"Pi", zeros}, {"Ps", zeros}}}}}}}};
}

std::vector<SentenceRun> TwoSentences() {
  SentenceRun a;
  a.id = 1;
  a.text = "one";
  a.folder = "/S/sentences/beads/01";
  a.frames = 4;
  a.evaluation = Evaluation({0.5, 1.0, 4.0, 2.0}, {1, -1, 0, 2.5}, {{1, true}, {3, false}},
                            {3, 3, 5, 1}, {0.3, 0.5});
  a.tracks.push_back({"tex_lin", 4, 2.0, {100, 200, 300, 400}, 1, 0.01});
  SentenceRun b;
  b.id = 2;
  b.text = "two";
  b.folder = "/S/sentences/beads/02";
  b.frames = 3;
  b.evaluation = Evaluation({1.5, 0.25, 0.75}, {0.5, 0, 0}, {{0, true}}, {2, 4, 6}, {0.4});
  b.tracks.push_back({"tex_lin", 3, 1.5, {500, 600, 700}, 0, 0.02});
  return {a, b};
}

TEST(SentenceSummary, PoolsEveryFrameOfEverySentence) {
  const Json s = SummariseSentences(TwoSentences(), {"tex_lin"}, "/S");
  const Json& t = s["tracks"]["tex_lin"];
  // Frames: 0.25 0.5 0.75 1 1.5 2 4 → median 1; p90: h = 6 × 0.9 = 5.4 → 2 + 0.4 × (4 − 2) = 2.8.
  EXPECT_DOUBLE_EQ(t["frames"]["rms_mm"]["median"].get<double>(), 1.0);
  EXPECT_NEAR(t["frames"]["rms_mm"]["p90"].get<double>(), 2.8, kHandQuantile);
  EXPECT_DOUBLE_EQ(t["frames"]["rms_mm"]["max"].get<double>(), 4.0);
  EXPECT_EQ(t["frames_above_3mm"].get<int>(), 1);
  EXPECT_EQ(s["frames"].get<int>(), 7);
  // Lip width over all frames: |e| = 1 1 0 2.5 0.5 0 0 → median 0.5.
  EXPECT_DOUBLE_EQ(t["frames"]["lip_mm"]["A"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(t["frames"]["lip_mm"]["B"].get<double>(), 0.0);
  // Neutral over frames: 1 2 3 3 4 5 6 → 3; modelling 0.3 0.4 0.5 → 0.4.
  EXPECT_DOUBLE_EQ(s["neutral"]["frames"]["rms_mm"]["median"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(s["modelling"]["rms_mm"]["median"].get<double>(), 0.4);
}

TEST(SentenceSummary, SamplesTheAcousticCentresOfEachSentence) {
  const Json s = SummariseSentences(TwoSentences(), {"tex_lin"}, "/S");
  const Json& c = s["tracks"]["tex_lin"]["centres"];
  // Centres: sentence 1 frames 1 (vowel), 3 (consonant) → 1.0, 2.0; sentence 2 frame 0 → 1.5.
  EXPECT_EQ(c["samples"].get<int>(), 3);
  EXPECT_DOUBLE_EQ(c["rms_mm"]["median"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(c["vowels"]["rms_mm"]["median"].get<double>(), 1.25);  // 1.0, 1.5
  EXPECT_DOUBLE_EQ(c["consonants"]["rms_mm"]["median"].get<double>(), 2.0);
  // |A′ error| at the centres: 1, 2.5, 0.5 → median 1, RMS √((1 + 6.25 + 0.25) / 3) = √2.5.
  EXPECT_DOUBLE_EQ(c["lip_mm"]["A"].get<double>(), 1.0);
  EXPECT_NEAR(c["lip_rms_mm"]["A"].get<double>(), std::sqrt(2.5), kHandQuantile);
  EXPECT_EQ(c["lip_abs_values"]["A"], (Json{1.0, 2.5, 0.5}));
  // Neutral at the centres: 3, 1, 2 → 2.
  EXPECT_DOUBLE_EQ(s["neutral"]["centres"]["rms_mm"]["median"].get<double>(), 2.0);
  EXPECT_EQ(s["centres"]["vowels"].get<int>(), 2);
  EXPECT_EQ(s["centres"]["consonants"].get<int>(), 1);
}

TEST(SentenceSummary, CountsEvaluationsAndSpeedOverAllTracks) {
  const Json s = SummariseSentences(TwoSentences(), {"tex_lin"}, "/S");
  const Json& t = s["tracks"]["tex_lin"];
  // 100 … 700: mean = median = 400; p95: h = 6 × 0.95 = 5.7 → 600 + 0.7 × 100 = 670.
  EXPECT_DOUBLE_EQ(t["evals_per_frame"]["mean"].get<double>(), 400);
  EXPECT_DOUBLE_EQ(t["evals_per_frame"]["median"].get<double>(), 400);
  EXPECT_NEAR(t["evals_per_frame"]["p95"].get<double>(), 670, kHandQuantileAt670);
  EXPECT_DOUBLE_EQ(t["frames_per_second"].get<double>(), 2.0);  // 7 frames in 3.5 s
  EXPECT_EQ(t["frames_at_budget"].get<int>(), 1);
}

TEST(SentenceSummary, OneRowPerSentenceWithItsLinks) {
  const Json s = SummariseSentences(TwoSentences(), {"tex_lin"}, "/S");
  ASSERT_EQ(s["sentences"].size(), 2u);
  const Json& a = s["sentences"][0];
  EXPECT_EQ(a["folder"], "sentences/beads/01");
  EXPECT_EQ(a["evaluation"], "sentences/beads/01/eval/evaluation.html");
  EXPECT_DOUBLE_EQ(a["tracks"]["tex_lin"]["rms_median_mm"].get<double>(), 1.5);  // 0.5 1 2 4
  EXPECT_DOUBLE_EQ(a["tracks"]["tex_lin"]["centres_rms_median_mm"].get<double>(), 1.5);  // 1, 2
  EXPECT_DOUBLE_EQ(a["tracks"]["tex_lin"]["frames_per_second"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s["sentences"][1]["tracks"]["tex_lin"]["rms_median_mm"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(a["neutral_rms_median_mm"].get<double>(), 3.0);
}

TEST(SentenceSummary, ReportsAMissingKey) {
  std::vector<SentenceRun> runs = TwoSentences();
  runs[1].evaluation["tracks"].erase("tex_lin");
  try {
    SummariseSentences(runs, {"tex_lin"}, "/S");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no 'tex_lin' in tracks"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace plavis::study
