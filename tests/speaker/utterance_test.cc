// Tests of the virtual speaker's timed articulation (corpora/speaker/utterance.h), and the end
// to end check the stimuli need: the world's [aba] inverted by the model built from the
// virtual studio (tracker/fit, thesis section 4.1.2.1).

#include "corpora/speaker/utterance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "core/error.h"
#include "corpora/speaker/recording_session.h"
#include "tests/test_util.h"
#include "tracker/build/model_builder.h"
#include "tracker/fit/ground_truth.h"

namespace plavis::speaker {
namespace {

constexpr double kFps = 50;

/// [aba] framed by silences, with the phone centres on frames: a at 0.28 s (frame 14), b at
/// 0.40 s (frame 20), a at 0.52 s (frame 26); 0.9 s, 45 frames.
std::vector<TimedPhone> Vcv(const std::string& v1, const std::string& c, const std::string& v2) {
  return {{0.0, 0.2, ""}, {0.2, 0.36, v1}, {0.36, 0.44, c}, {0.44, 0.6, v2}, {0.6, 0.9, ""}};
}

std::vector<double> Field(const std::vector<Controls>& track, double Controls::*field) {
  std::vector<double> out;
  for (const auto& c : track) out.push_back(c.*field);
  return out;
}

void ExpectControlsNear(const Controls& a, const Controls& b, double tol, const std::string& what) {
  for (double Controls::*f :
       {&Controls::jaw_open_deg, &Controls::jaw_protrusion_mm, &Controls::lip_rounding,
        &Controls::lip_protrusion_mm, &Controls::lower_lip_raise_mm, &Controls::upper_lip_raise_mm,
        &Controls::smile, &Controls::larynx_mm}) {
    EXPECT_NEAR(a.*f, b.*f, tol) << what;
  }
}

double InnerLipGap(const VirtualSpeaker& speaker, const Posture& posture) {
  int upper = -1, lower = -1;
  for (std::size_t i = 0; i < speaker.points().size(); ++i) {
    if (speaker.points()[i].name == "lip_inner_03") upper = static_cast<int>(i);
    if (speaker.points()[i].name == "lip_inner_09") lower = static_cast<int>(i);
  }
  EXPECT_GE(upper, 0);
  EXPECT_GE(lower, 0);
  return (posture.points.col(upper) - posture.points.col(lower)).norm();
}

TEST(ControlTrack, AbaHitsItsTargetsAndSilencesAreRest) {
  const auto track = ControlTrack(Vcv("a", "b", "a"), 0.9);
  ASSERT_EQ(track.size(), 45u);  // ceil(0.9 · 50)
  ExpectControlsNear(track[14], TargetOf("a"), 1e-9, "first [a]");
  ExpectControlsNear(track[26], TargetOf("a"), 1e-9, "second [a]");
  // Bilabial closure held over the central half of [b]: 0.38 … 0.42 s, frames 19 to 21.
  for (int k : {19, 20, 21}) ExpectControlsNear(track[k], TargetOf("aba"), 1e-9, "[b]");
  // Rest until 0.2 − 0.15 s, and again from 0.6 + 0.15 s: frames 0-2 and 38-44.
  for (int k : {0, 1, 2, 38, 39, 44}) {
    ExpectControlsNear(track[k], TargetOf("rest"), 0, "silence frame " + std::to_string(k));
  }
  EXPECT_GT(track[5].jaw_open_deg, TargetOf("rest").jaw_open_deg);  // already moving
}

TEST(ControlTrack, ClosedLipsAtTheCentreOfBAndOpenJawOnA) {
  const VirtualSpeaker speaker;
  const auto track = ControlTrack(Vcv("a", "b", "a"), 0.9);
  const double gap_b = InnerLipGap(speaker, speaker.Articulate(track[20]));
  const double gap_a = InnerLipGap(speaker, speaker.Articulate(track[14]));
  EXPECT_LE(gap_b, 0.5);  // the bar for a closure
  EXPECT_GT(gap_a, 8.0);  // SPEC 7: lip opening about 20 mm on [a]; at least well open
  std::cout << "inner lip gap: [b] " << gap_b << " mm, [a] " << gap_a << " mm\n";
}

TEST(ControlTrack, RoundingKeptThroughConsonantsAndAnticipated) {
  for (const char* c : {"b", "d", "s", "l"}) {
    const auto track = ControlTrack(Vcv("u", c, "u"), 0.9);
    // From the first [u]'s centre to the second's, the rounding stays at least that of the
    // consonant in [uCu] (≥ 0.85 · 1 for [s], 0.9 for [b d l]).
    const double floor =
        std::min(TargetOf("u").lip_rounding, TargetOf(std::string("u") + c + "u").lip_rounding);
    EXPECT_GE(floor, 0.85);
    for (int k = 14; k <= 26; ++k) EXPECT_GE(track[k].lip_rounding, floor - 1e-12) << c << k;
  }
  // [ibu]: the consonant is already rounded for the [u] (rounding of [ubu], 0.9) after the
  // spread [i] (−1).
  const auto track = ControlTrack(Vcv("i", "b", "u"), 0.9);
  EXPECT_NEAR(track[20].lip_rounding, TargetOf("ubu").lip_rounding, 1e-9);
  EXPECT_NEAR(track[14].lip_rounding, -1.0, 1e-9);
}

TEST(ControlTrack, ContinuousAndWithinRanges) {
  const auto track = ControlTrack(Vcv("a", "b", "a"), 0.9);
  // Minimum jerk over an interval T moves at most 15/8 · Δ / T: [a] (11.5°) at 0.28 s to the
  // closure of [aba] (2 + 0.3 · 11.5 = 5.45°) at 0.38 s, so 1.875 · 6.05° · 0.02 / 0.1 per
  // frame at most.
  const double bound = 1.875 * (11.5 - 5.45) * 0.02 / 0.1;
  const auto jaw = Field(track, &Controls::jaw_open_deg);
  double largest = 0;
  for (std::size_t k = 1; k < jaw.size(); ++k)
    largest = std::max(largest, std::abs(jaw[k] - jaw[k - 1]));
  EXPECT_LE(largest, bound + 1e-9);
  EXPECT_GT(largest, 0.5 * bound);  // and it does move
  // A sentence-like sequence through extreme targets stays within the controls' ranges.
  const std::vector<TimedPhone> phones = {
      {0.05, 0.15, "i"}, {0.15, 0.2, "S"}, {0.2, 0.3, "u"},  {0.3, 0.35, "f"}, {0.35, 0.45, "a"},
      {0.45, 0.5, "m"},  {0.5, 0.6, "y"},  {0.6, 0.65, "z"}, {0.7, 0.8, "e~"}, {0.8, 0.85, "p"}};
  for (const auto& c : ControlTrack(phones, 1.0)) {
    EXPECT_GE(c.jaw_open_deg, 0);
    EXPECT_GE(c.lip_rounding, -1);
    EXPECT_LE(c.lip_rounding, 1);
    EXPECT_GE(c.lip_protrusion_mm, 0);
    EXPECT_GE(c.smile, 0);
    EXPECT_LE(c.smile, 1);
  }
}

TEST(ControlTrack, BadPhonesAreNamed) {
  const auto message = [](const std::vector<TimedPhone>& phones, double duration) {
    try {
      ControlTrack(phones, duration);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({{0, 0.1, "a"}, {0.1, 0.2, "x"}}, 1).rfind("phone 2 ('x'): unknown viseme", 0),
            0u);
  EXPECT_EQ(message({{0, 0.2, "a"}, {0.1, 0.3, "b"}}, 1),
            "phone 2 ('b'): starts at 0.1 s, before the previous phone ends (0.2 s): phones "
            "must be in order and must not overlap");
  EXPECT_EQ(message({{0.2, 0.1, "a"}}, 1), "phone 1 ('a'): [0.2, 0.1] s, expected start < end");
  EXPECT_EQ(message({{0.5, 1.5, "a"}}, 1),
            "phone 1 ('a'): [0.5, 1.5] s lies outside the utterance [0, 1] s");
  EXPECT_EQ(message({{0, 0.1, "aba"}}, 1), "phone 1 ('aba'): not a single phoneme");
  EXPECT_EQ(message({}, 0), "utterance: duration 0 s, expected > 0");
}

TEST(ArticulateTrack, OneTokenForTheWholeUtterance) {
  const VirtualSpeaker speaker;
  const auto track = ControlTrack(Vcv("a", "b", "a"), 0.9);
  const std::vector<Controls> two = {track[0], track[1]};  // both rest
  const auto postures = ArticulateTrack(speaker, two, 17);
  ASSERT_EQ(postures.size(), 2u);
  EXPECT_EQ(postures[0].points, postures[1].points);
  EXPECT_EQ(postures[0].points, speaker.Articulate(track[0], 17).points);
  EXPECT_GT((postures[0].points - speaker.Articulate(track[0], 18).points).norm(), 1e-3);
}

/// The model built from the virtual studio, once for the end-to-end test.
class UtteranceInversion : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing::TempDir dir;
    RecordSession(VirtualSpeaker(), StudioOptions{}, dir / "session", true);
    const tracker::SessionData session = tracker::ReadSession(dir / "session");
    tracker::BuildOptions options;
    options.quiet = true;
    model_ = new tracker::ShapeModel(tracker::BuildModel(session, options).pca.model);
  }
  static void TearDownTestSuite() { delete model_; }
  static tracker::ShapeModel* model_;
};
tracker::ShapeModel* UtteranceInversion::model_ = nullptr;

TEST_F(UtteranceInversion, WorldAbaIsInvertedWithinTheModellingError) {
  const VirtualSpeaker speaker;
  const auto controls = ControlTrack(Vcv("a", "b", "a"), 0.9);
  const auto postures = ArticulateTrack(speaker, controls, 5);
  // The world's points in the model's order, by name.
  std::vector<int> column;
  for (const auto& p : model_->points()) {
    int found = -1;
    for (std::size_t i = 0; i < speaker.points().size(); ++i) {
      if (speaker.points()[i].name == p.name) found = static_cast<int>(i);
    }
    ASSERT_GE(found, 0) << p.name;
    column.push_back(found);
  }
  std::vector<Eigen::Matrix3Xd> frames;
  for (const auto& posture : postures) {
    Eigen::Matrix3Xd x(3, model_->point_count());
    for (int i = 0; i < model_->point_count(); ++i) x.col(i) = posture.points.col(column[i]);
    frames.push_back(std::move(x));
  }
  const tracker::Trajectory t = tracker::GroundTruthTrajectory(*model_, frames, kFps);
  ASSERT_EQ(t.frames.size(), 45u);
  // Every frame within the thesis's bar for the modelling error of a viseme (< 1 mm).
  double worst = 0, sum = 0;
  for (const auto& f : t.frames) {
    worst = std::max(worst, f.cost);
    sum += f.cost;
  }
  EXPECT_LT(worst, 1.0);
  // jaw1 follows the world's jaw opening (the build's correlation over the visemes: 0.99).
  const auto jaw = Field(controls, &Controls::jaw_open_deg);
  double mj = 0, ma = 0;
  for (int k = 0; k < 45; ++k) mj += jaw[k] / 45, ma += t.frames[k].alpha(0) / 45;
  double sjj = 0, saa = 0, sja = 0;
  for (int k = 0; k < 45; ++k) {
    const double dj = jaw[k] - mj, da = t.frames[k].alpha(0) - ma;
    sjj += dj * dj;
    saa += da * da;
    sja += dj * da;
  }
  const double r = sja / std::sqrt(sjj * saa);
  EXPECT_GT(r, 0.95);
  std::cout << "[aba] inversion: RMS per frame mean " << sum / 45 << " mm, max " << worst
            << " mm; corr(jaw1, jaw_open_deg) = " << r << "\n";
}

}  // namespace
}  // namespace plavis::speaker
