// Tests of the whole evaluation (tracker/eval/evaluation.h, evaluate_files.h): truths and
// tracks that differ by known α offsets on the hand-made model (closed-form errors, see
// eval_hand_model.h), sampling at acoustic centres, trees, the JSON keys, the files' errors.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/error.h"
#include "tests/test_util.h"
#include "tests/tracker/eval_hand_model.h"
#include "tracker/eval/evaluate_files.h"
#include "tracker/eval/evaluation.h"

namespace plavis::tracker {
namespace {

// Errors in closed form on the hand-made model (values of order 1 to 10 mm or σ) against the
// evaluation computed in double: double rounding only.
constexpr double kDoubleRounding = 1e-12;

using eval_testing::HandModel;
using eval_testing::HandRms;

/// 10 frames at 50 Hz, α_k = (0.2k, −0.1k) plus `offset` on the frames `on` accepts.
template <typename On>
Trajectory Track(Eigen::Vector2d offset, On on, int evals0 = 0) {
  Trajectory t;
  t.parameters = {"jaw1", "lips1"};
  for (int k = 0; k < 10; ++k) {
    TrajectoryFrame f;
    f.time_s = k / 50.0;
    f.frame = k;
    f.alpha = Eigen::Vector2d(0.2 * k, -0.1 * k) + (on(k) ? offset : Eigen::Vector2d::Zero());
    f.cost = 0.25;
    f.evals = evals0 + k;
    t.frames.push_back(f);
  }
  return t;
}
auto kAll = [](int) { return true; };
auto kEven = [](int k) { return k % 2 == 0; };

EvaluationInput Input() {
  EvaluationInput in;
  in.model_folder = "M";
  in.truth = {"truth", "truth.tsv", Track(Eigen::Vector2d::Zero(), kAll)};
  in.tracks.push_back({"jaw", "jaw.tsv", Track(Eigen::Vector2d(0.5, 0), kAll, 10)});
  in.tracks.push_back({"lips", "lips.tsv", Track(Eigen::Vector2d(0, 1), kAll)});
  in.tracks.push_back({"even", "even.tsv", Track(Eigen::Vector2d(0.5, 0), kEven)});
  return in;
}

TEST(Evaluation, ErrorsOfConstantOffsetsHaveTheirClosedForms) {
  const core::Json e = Evaluate(HandModel(), Input());
  const core::Json& jaw = e["tracks"]["jaw"];
  EXPECT_EQ(jaw["frames"], 10);
  // Δα = (0.5, 0) on every frame: RMS = √(25/32); B' error 2 · 0.5 = 1, Pi 0.5, A' and Ps 0.
  for (const char* k : {"median", "p90", "max"}) {
    EXPECT_NEAR(jaw["rms_mm"][k].get<double>(), std::sqrt(25.0 / 32), kDoubleRounding) << k;
  }
  EXPECT_NEAR(jaw["lip_mm"]["A"].get<double>(), 0, kDoubleRounding);
  EXPECT_NEAR(jaw["lip_mm"]["B"].get<double>(), 1, kDoubleRounding);
  EXPECT_NEAR(jaw["lip_mm"]["Pi"].get<double>(), 0.5, kDoubleRounding);
  EXPECT_NEAR(jaw["lip_mm"]["Ps"].get<double>(), 0, kDoubleRounding);
  EXPECT_NEAR(jaw["parameter_rms_sigma"]["jaw1"].get<double>(), 0.5, kDoubleRounding);
  // evals 10 … 19: mean = median = 14.5.
  EXPECT_DOUBLE_EQ(jaw["evals_per_frame"]["mean"].get<double>(), 14.5);
  EXPECT_DOUBLE_EQ(jaw["evals_per_frame"]["median"].get<double>(), 14.5);
  // Δα = (0, 1): RMS √1.25; A' 2, Pi 2, Ps 2, B' 0.
  const core::Json& lips = e["tracks"]["lips"];
  EXPECT_NEAR(lips["rms_mm"]["median"].get<double>(), std::sqrt(1.25), kDoubleRounding);
  for (const char* k : {"A", "Pi", "Ps"}) {
    EXPECT_NEAR(lips["lip_mm"][k].get<double>(), 2, kDoubleRounding) << k;
  }
  EXPECT_NEAR(lips["lip_mm"]["B"].get<double>(), 0, kDoubleRounding);
  // Offset on the 5 even frames only: sorted errors 0 ×5, r ×5 → median (0 + r)/2 (type 7),
  // p90 at h = 8.1 → r, max r, mean r/2.
  const double r = std::sqrt(25.0 / 32);
  const core::Json& even = e["tracks"]["even"];
  EXPECT_NEAR(even["rms_mm"]["median"].get<double>(), r / 2, kDoubleRounding);
  EXPECT_NEAR(even["rms_mm"]["p90"].get<double>(), r, kDoubleRounding);
  EXPECT_NEAR(even["rms_mm"]["mean"].get<double>(), r / 2, kDoubleRounding);
  EXPECT_NEAR(even["lip_mm"]["B"].get<double>(), 0.5, kDoubleRounding);  // |errors| 0 ×5 and 1 ×5
}

TEST(Evaluation, NeutralBaselineIsTheErrorOfTheAllZeroTrajectory) {
  const core::Json e = Evaluate(HandModel(), Input());
  // Truth α_k = (0.2k, −0.1k) against 0: da + 2db = 0, so RMS_k = k √((24 · 0.04 + 6 · 0.01)/8)
  // = k √0.1275; k = 0 … 9: median 4.5 √0.1275, max 9 √0.1275.
  EXPECT_NEAR(e["neutral"]["rms_mm"]["median"].get<double>(), 4.5 * std::sqrt(0.1275),
              kDoubleRounding);
  EXPECT_NEAR(e["neutral"]["rms_mm"]["max"].get<double>(), 9 * std::sqrt(0.1275), kDoubleRounding);
  EXPECT_NEAR(HandRms(0.2 * 9, -0.1 * 9), 9 * std::sqrt(0.1275), kDoubleRounding);
  // Truth lips at k: A' = 50 − 0.2k, B' = 7 + 0.4k against 50 and 7.
  EXPECT_NEAR(e["neutral"]["lip_mm"]["B"].get<double>(), 0.4 * 4.5, kDoubleRounding);
  EXPECT_NEAR(e["truth"]["per_frame"]["B"][9].get<double>(), 7 + 3.6, kDoubleRounding);
  EXPECT_EQ(e["format"], "plavis-evaluation-1");
  EXPECT_EQ(e["model"]["lip_landmarks"]["inner_upper"], "lip_inner_03");
  EXPECT_TRUE(e["labels"].is_null());
  EXPECT_TRUE(e["trees"].is_null());
}

TEST(Evaluation, SamplesAtTheAcousticCentresAndBuildsTheTrees) {
  EvaluationInput in = Input();
  in.labels_file = "x.TextGrid";
  // Centres at frames 2 (a), 4 (b), 6 (i), 8 (b): all even.
  in.phones = {{"a", true, 0.02, 0.06, 0.04, 2},
               {"b", false, 0.06, 0.10, 0.08, 4},
               {"i", true, 0.10, 0.14, 0.12, 6},
               {"b", false, 0.14, 0.18, 0.16, 8}};
  const core::Json e = Evaluate(HandModel(), in);
  const double r = std::sqrt(25.0 / 32);
  const core::Json& even = e["tracks"]["even"]["acoustic_centres"];
  EXPECT_EQ(even["samples"], 4);
  // Every centre is offset.
  EXPECT_NEAR(even["rms_mm"]["median"].get<double>(), r, kDoubleRounding);
  EXPECT_EQ(even["vowels"]["samples"], 2);
  EXPECT_EQ(even["consonants"]["samples"], 2);
  EXPECT_EQ(even["per_phoneme"]["b"]["samples"], 2);
  EXPECT_NEAR(even["per_phoneme"]["i"]["rms_mm"]["max"].get<double>(), r, kDoubleRounding);
  // The neutral posture at [i] (frame 6): Δα = (1.2, −0.6), da + 2db = 0 → 6 √0.1275.
  EXPECT_NEAR(
      e["neutral"]["acoustic_centres"]["per_phoneme"]["i"]["rms_mm"]["median"].get<double>(),
      6 * std::sqrt(0.1275), kDoubleRounding);
  // Vowel tree of the truth: one sample of [a] (frame 2) and one of [i] (frame 6): D = the
  // distance of the postures, Δα = (0.8, −0.4): √(24 · 0.64 + 6 · 0.16) = √16.32; ward.D2
  // merges two singletons at their distance.
  const core::Json& vowels = e["trees"]["vowels"]["truth"];
  EXPECT_EQ(vowels["labels"], (std::vector<std::string>{"a", "i"}));
  EXPECT_NEAR(vowels["height"][0].get<double>(), std::sqrt(16.32), kDoubleRounding);
  EXPECT_NEAR(vowels["dissimilarity_mm"][0][1].get<double>(), std::sqrt(16.32), kDoubleRounding);
  EXPECT_TRUE(e["trees"]["consonants"]["truth"].is_null());  // [b] alone
  EXPECT_EQ(e["labels"]["phones"].size(), 4u);
}

TEST(Evaluation, TracksMustMatchTheTruth) {
  EvaluationInput in = Input();
  in.tracks[1].trajectory.frames.pop_back();
  try {
    Evaluate(HandModel(), in);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "lips.tsv: 9 frames, but the truth truth.tsv has 10");
  }
  in = Input();
  for (auto& f : in.tracks[0].trajectory.frames) f.time_s *= 2;  // 25 frames/s
  try {
    Evaluate(HandModel(), in);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "jaw.tsv: 25 frames/s, but the truth truth.tsv has 50");
  }
  in = Input();
  for (auto& f : in.tracks[2].trajectory.frames) f.time_s += 0.1;
  try {
    Evaluate(HandModel(), in);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "even.tsv: starts at 0.1 s, but the truth truth.tsv at 0 s");
  }
}

TEST(EvaluateFiles, ParsesTrackArguments) {
  const auto [name, path] = ParseTrackArgument("tex_lin=out/t.tsv");
  EXPECT_EQ(name, "tex_lin");
  EXPECT_EQ(path, "out/t.tsv");
  EXPECT_THROW(ParseTrackArgument("tex_lin"), core::InputError);
  EXPECT_THROW(ParseTrackArgument("=t.tsv"), core::InputError);
  EXPECT_THROW(ParseTrackArgument("a="), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
