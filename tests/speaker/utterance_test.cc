// Tests of the virtual speaker's timed articulation (corpora/speaker/utterance.h), and the end
// to end check the stimuli need: the world's [aba] inverted by the model built from the
// virtual studio (tracker/fit, thesis section 4.1.2.1).

#include "corpora/speaker/utterance.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "core/error.h"
#include "core/random.h"
#include "core/text.h"
#include "corpora/speaker/recording_session.h"
#include "tests/test_util.h"
#include "tracker/build/model_builder.h"
#include "tracker/fit/ground_truth.h"
#include "tracker/model/face_mesh.h"

namespace plavis::speaker {
namespace {

constexpr double kFps = 50;
// Values that are exact in real numbers (a control copied from its target, a frame rate from
// times k / fps): double rounding only.
constexpr double kDoubleRounding = 1e-9;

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
  EXPECT_LE(gap_b, 0.5);  // a closure (docs/TRAJECTORIES.md: lips closed, ≤ 0.5 mm, at [b])
  EXPECT_GT(gap_a, 8.0);  // docs/SPEAKER.md: lip opening about 20 mm on [a]; at least well open
  std::cout << core::Format("inner lip gap: [b] %.3f mm, [a] %.3f mm\n", gap_b, gap_a);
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
  EXPECT_NEAR(track[20].lip_rounding, TargetOf("ubu").lip_rounding, kDoubleRounding);
  EXPECT_NEAR(track[14].lip_rounding, -1.0, kDoubleRounding);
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

/// The model built from the virtual studio, once for the tests below.
class UtteranceInversion : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    StudioOptions studio;
    studio.tracking = false;  // the model needs the four views only
    RecordSession(VirtualSpeaker(), studio, *dir_ / "session", true);
    session_ = new tracker::SessionData(tracker::ReadSession(*dir_ / "session"));
    tracker::BuildOptions options;
    options.quiet = true;
    result_ = new tracker::BuildResult(tracker::BuildModel(*session_, options));
    model_ = &result_->pca.model;
  }
  static void TearDownTestSuite() {
    delete result_;
    delete session_;
    delete dir_;
  }
  static testing::TempDir* dir_;
  static tracker::SessionData* session_;
  static tracker::BuildResult* result_;
  static const tracker::ShapeModel* model_;
};
testing::TempDir* UtteranceInversion::dir_ = nullptr;
tracker::SessionData* UtteranceInversion::session_ = nullptr;
tracker::BuildResult* UtteranceInversion::result_ = nullptr;
const tracker::ShapeModel* UtteranceInversion::model_ = nullptr;

TEST_F(UtteranceInversion, ModelFolderCarriesTheFaceMeshWithTheMouthOpen) {
  tracker::WriteModelFolder(*result_, *session_, *dir_ / "model");
  ASSERT_TRUE(std::filesystem::exists(*dir_ / "model" / "mesh.tsv"));
  const tracker::FaceMesh mesh = tracker::LoadFaceMesh(*dir_ / "model", *model_);
  EXPECT_EQ(mesh.triangles, tracker::BuildFaceMesh(*model_).triangles);
  std::map<std::pair<int, int>, int> uses;
  std::set<int> vertices;
  for (const auto& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[e], b = t[(e + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
      vertices.insert(a);
    }
  }
  EXPECT_FALSE(vertices.count(model_->PointIndex("LT")));
  EXPECT_FALSE(vertices.count(model_->PointIndex("upper_incisors")));
  // A face with an open mouth is a disk with one hole: V − E + F = 0, no edge in three
  // triangles, and the inner lip contour is the hole's border.
  EXPECT_EQ(static_cast<long>(vertices.size()) - static_cast<long>(uses.size()) +
                static_cast<long>(mesh.triangles.size()),
            0);
  for (const auto& [edge, n] : uses) EXPECT_LE(n, 2);
  for (int k = 0; k < 12; ++k) {
    const int a = model_->PointIndex(core::Format("lip_inner_%02d", k));
    const int b = model_->PointIndex(core::Format("lip_inner_%02d", (k + 1) % 12));
    const std::pair<int, int> edge(std::min(a, b), std::max(a, b));
    EXPECT_EQ(uses[edge], 1) << k;
  }
  // Outward: on the front of the face (centroid ahead of the incisors) normals point to +z.
  const Eigen::Matrix3Xd x = model_->SynthesizePoints(Eigen::VectorXd::Zero(7));
  int front = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = x.col(t[0]), b = x.col(t[1]), c = x.col(t[2]);
    if ((a + b + c).z() / 3 < 0) continue;
    ++front;
    EXPECT_GT((b - a).cross(c - a).z(), 0);
  }
  EXPECT_GT(front, 100);
  std::cout << core::Format("face mesh: %zu triangles on %zu of %d points\n", mesh.triangles.size(),
                            vertices.size(), model_->point_count());
}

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
  const auto clock = std::chrono::steady_clock::now();
  const tracker::Trajectory t = tracker::GroundTruthTrajectory(*model_, frames, kFps);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
  ASSERT_EQ(t.frames.size(), 45u);
  // Every frame within the thesis's bar for the modelling error of a viseme (< 1 mm).
  double worst = 0, sum = 0, evals = 0;
  for (const auto& f : t.frames) {
    worst = std::max(worst, f.cost);
    sum += f.cost;
    evals += f.evals / 45.0;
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
  tracker::SmoothingOptions raw_options;
  raw_options.half_width = 0;
  const tracker::Trajectory raw =
      tracker::GroundTruthTrajectory(*model_, frames, kFps, raw_options);
  double raw_sum = 0, raw_worst = 0;
  for (const auto& f : raw.frames) {
    raw_sum += f.cost;
    raw_worst = std::max(raw_worst, f.cost);
  }
  std::cout << core::Format("unsmoothed inversion: RMS per frame mean %.3f mm, max %.3f mm\n",
                            raw_sum / 45, raw_worst);
  // With labelling-like noise on the points (N(0, 0.15 mm) per coordinate, about the studio's
  // triangulation error), the error of the delivered posture against the world's own points.
  core::Rng rng(1);
  std::vector<Eigen::Matrix3Xd> noisy = frames;
  for (auto& f : noisy) {
    for (Eigen::Index k = 0; k < f.size(); ++k) f.data()[k] += 0.15 * core::Gaussian(rng);
  }
  for (int h : {0, 1, 2}) {
    tracker::SmoothingOptions o;
    o.half_width = h;
    const tracker::Trajectory n = tracker::GroundTruthTrajectory(*model_, noisy, kFps, o);
    double truth_error = 0;
    for (int k = 0; k < 45; ++k) {
      truth_error +=
          tracker::RmsResidual(*model_, n.frames[k].alpha, n.frames[k].pose, frames[k]) / 45;
    }
    EXPECT_LT(truth_error, 1.0) << h;
    std::cout << core::Format("noisy points, h = %d: RMS against the world's points %.3f mm\n", h,
                              truth_error);
  }
  // Through the file format too (what the renderer will read).
  tracker::WriteTrajectory(t, *dir_ / "aba.tsv");
  const tracker::Trajectory back =
      tracker::ReadTrajectory(*dir_ / "aba.tsv", model_->parameter_names());
  EXPECT_NEAR(back.FrameRate(), kFps, kDoubleRounding);
  EXPECT_EQ(back.frames[20].alpha, t.frames[20].alpha);
  for (int k = 0; k < 45; k += 4) {
    std::cout << core::Format("  frame %d: jaw_open %.2f deg, jaw1 %.3f, RMS %.3f mm\n", k, jaw[k],
                              t.frames[k].alpha(0), t.frames[k].cost);
  }
  EXPECT_GT(r, 0.95);
  std::cout << core::Format(
      "[aba] inversion: RMS per frame mean %.3f mm, max %.3f mm; corr(jaw1, jaw_open_deg) = "
      "%.4f; %.1f evaluations per frame, %.4f s for 45 frames\n",
      sum / 45, worst, r, evals, seconds);
}

}  // namespace
}  // namespace plavis::speaker
