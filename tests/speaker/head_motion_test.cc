// Tests of the head motion during utterances (corpora/speaker/head_motion.h) and of its
// recovery in the ground truth of a take (speaker_recordings.h): the process's σ and band
// checked through its derivatives, the pivot left in place by the rotations, and the ground
// truth's pose following the applied motion (the inversion is equivariant under a rigid motion
// of the observed points), with the pose constant when the head rests.

#include "corpora/speaker/head_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/error.h"
#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/speaker_recordings.h"
#include "tests/test_util.h"
#include "tracker/build/model_builder.h"
#include "tracker/model/face_mesh.h"

namespace plavis::speaker {
namespace {

constexpr double kDegree = M_PI / 180;
// Time averages over 2000 s are within a few per cent of the process's: 10 % of σ = 2 mm.
constexpr double kRmsTolerance_mm = 0.2;
// R c + t = c exactly in real numbers: what is left is double rounding of mm-sized values.
constexpr double kDoubleRounding_mm = 1e-9;

std::vector<double> Times(double fps, int n, double t0 = 0) {
  std::vector<double> t(n);
  for (int k = 0; k < n; ++k) t[k] = t0 + k / fps;
  return t;
}

double Rms(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v * v;
  return std::sqrt(s / x.size());
}

TEST(HeadMotion, OffIsTheRestPose) {
  const auto poses = HeadMotion(HeadMotionOptions{}, Times(50, 100));
  ASSERT_EQ(poses.size(), 100u);
  for (const auto& p : poses) {
    EXPECT_EQ(p.t, Eigen::Vector3d::Zero());
    EXPECT_EQ(p.r, Eigen::Vector3d::Zero());
  }
}

TEST(HeadMotion, SigmaAndBandOfEachCoordinate) {
  // A translation-only motion, σ = 2 mm, band [0.1, 1] Hz, sampled for 2000 s at 20 Hz.
  // For a process whose power lies in [f1, f2] with variance σ², the RMS of its derivative lies
  // in [2π f1 σ, 2π f2 σ] and that of its second derivative in [(2π f1)² σ, (2π f2)² σ]; white
  // or random-walk noise would break the upper bounds (its derivative's RMS grows with the
  // sampling rate). Over 2000 s (200 periods of the slowest line), the time averages are within
  // a few per cent of the process's; the checks allow 10 %.
  HeadMotionOptions options;
  options.translation_mm = 2;
  const double fps = 20;
  const auto poses = HeadMotion(options, Times(fps, 40000));
  for (int c = 0; c < 3; ++c) {
    std::vector<double> x, dx, ddx;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      x.push_back(poses[k].t(c));
      EXPECT_EQ(poses[k].r, Eigen::Vector3d::Zero());
      if (k >= 1) dx.push_back((poses[k].t(c) - poses[k - 1].t(c)) * fps);
      if (k >= 2)
        ddx.push_back((poses[k].t(c) - 2 * poses[k - 1].t(c) + poses[k - 2].t(c)) * fps * fps);
    }
    EXPECT_NEAR(Rms(x), 2.0, kRmsTolerance_mm) << c;
    EXPECT_GT(Rms(dx), 0.9 * 2 * M_PI * 0.1 * 2);
    EXPECT_LT(Rms(dx), 1.1 * 2 * M_PI * 1.0 * 2);
    EXPECT_GT(Rms(ddx), 0.9 * std::pow(2 * M_PI * 0.1, 2) * 2);
    EXPECT_LT(Rms(ddx), 1.1 * std::pow(2 * M_PI * 1.0, 2) * 2);
  }
}

TEST(HeadMotion, RotationsTurnAboutThePivotAndTimeNotFrameRateDecides) {
  HeadMotionOptions options;
  options.rotation_deg = 1;
  // Rotation only: R c + t = R c + (c − R c) = c, the pivot stays put.
  const auto poses = HeadMotion(options, Times(50, 200));
  double largest = 0;
  for (const auto& p : poses) {
    EXPECT_NEAR((p.Apply(options.pivot) - options.pivot).norm(), 0, kDoubleRounding_mm);
    largest = std::max(largest, p.r.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest, 0.3 * kDegree);  // it does move (σ = 1°)
  // The pose of an instant is the same at 25 and 50 frames/s (a continuous-time process).
  const auto at25 = HeadMotion(options, Times(25, 100, -0.25));
  const auto at50 = HeadMotion(options, Times(50, 200, -0.25));
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(at25[k].r, at50[2 * k].r);
    EXPECT_EQ(at25[k].t, at50[2 * k].t);
  }
  // Another seed, another motion.
  options.seed += 1;
  EXPECT_NE(HeadMotion(options, Times(50, 10))[5].r, poses[5].r);
  options.rotation_deg = 11;
  EXPECT_THROW(HeadMotion(options, Times(50, 10)), core::InputError);
}

/// The model built from a session of the virtual studio (four views only), once.
class HeadMotionTake : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    StudioOptions studio;
    studio.tracking = false;
    RecordSession(*speaker_, studio, *dir_ / "session", true);
    tracker::BuildOptions options;
    options.quiet = true;
    model_ = std::make_shared<tracker::ShapeModel>(
        tracker::BuildModel(tracker::ReadSession(*dir_ / "session"), options).pca.model);
  }
  static void TearDownTestSuite() {
    model_.reset();
    delete dir_;
  }
  static Take Record(const HeadMotionOptions& motion) {
    RecordingOptions options;
    options.head_motion = motion;
    VirtualRecordings source(speaker_, model_, tracker::BuildFaceMesh(*model_), options);
    return source.Record("aba", -0.25, 67, 50);
  }
  static inline testing::TempDir* dir_ = nullptr;
  static inline std::shared_ptr<const VirtualSpeaker> speaker_ =
      std::make_shared<const VirtualSpeaker>();
  static inline std::shared_ptr<tracker::ShapeModel> model_;
};

TEST_F(HeadMotionTake, TheGroundTruthPoseFollowsTheAppliedMotion) {
  const Take rest = Record({});
  HeadMotionOptions motion;
  motion.translation_mm = 2;
  motion.rotation_deg = 1;
  const Take moving = Record(motion);
  ASSERT_EQ(rest.ground_truth.frames.size(), 67u);
  ASSERT_EQ(moving.ground_truth.frames.size(), 67u);

  // Head rest: every head pose is the identity, and the ground truth's pose (world_from_model:
  // the model's skull frame, defined by its rigid points, differs from the speaker's by a
  // fixed offset) is constant up to what the articulation leaks into the joint fit of pose
  // and α (thesis 4.1.2.1: all the model's controls are estimated together). The leak is the
  // rigid part of the model's residual e (RMS about 0.5 mm, the `cost` column): for a residual
  // uncorrelated with rigid motions over N_eff ≈ 30 independent regions of the face it moves
  // t by about RMS(e) / √N_eff ≈ 0.09 mm and r by that over the face's radius of gyration
  // (50 mm): 0.1°; two frames differ by √2 times that. The checks allow twice: 0.25 mm, 0.2°.
  const auto& r0 = rest.ground_truth.frames.front().pose;
  double spread_t = 0, spread_r = 0;
  for (std::size_t k = 0; k < rest.head_poses.size(); ++k) {
    EXPECT_EQ(rest.head_poses[k].t, Eigen::Vector3d::Zero());
    const auto& p = rest.ground_truth.frames[k].pose;
    spread_t = std::max(spread_t, (p.t - r0.t).norm());
    spread_r = std::max(spread_r, (p.r - r0.r).cwiseAbs().maxCoeff() / kDegree);
  }
  EXPECT_LT(spread_t, 0.25);
  EXPECT_LT(spread_r, 0.2);

  // With motion: the inversion of H·Y is H∘(the inversion of Y) (the cost is invariant under a
  // rigid motion of the observed points and the model's pose), so the ground truth's pose is
  // the applied head pose H(k) composed with the rest take's pose P0(k), and α is unchanged.
  // What separates them: the Levenberg-Marquardt stopping rule (~1e-6 mm) and the temporal
  // smoothing ([1 2 1] / 4), applied to the composed pose's Euler angles and translation rather
  // than to H alone: it changes a smooth series by about a quarter of its second difference.
  // The motion's lines are at most 1 Hz: its second difference per frame is at most
  // σ √(2K) (2π · 1 Hz / 50 Hz)² = 2 mm · 4 · 0.0158 = 0.13 mm (0.063° for 1°), and about 100 mm
  // of lever arm turn 0.016° into 0.03 mm: within 0.1 mm and 0.05°.
  double worst_t = 0, worst_r = 0, worst_alpha = 0, moved = 0;
  for (std::size_t k = 0; k < moving.head_poses.size(); ++k) {
    const tracker::RigidMotion& h = moving.head_poses[k];
    const tracker::RigidMotion& p0 = rest.ground_truth.frames[k].pose;
    const Eigen::Matrix3d rotation = h.Rotation() * p0.Rotation();
    const Eigen::Vector3d translation = h.Rotation() * p0.t + h.t;
    const auto& p = moving.ground_truth.frames[k].pose;
    worst_t = std::max(worst_t, (p.t - translation).norm());
    const Eigen::Matrix3d delta = p.Rotation() * rotation.transpose();
    worst_r =
        std::max(worst_r, std::acos(std::clamp((delta.trace() - 1) / 2, -1.0, 1.0)) / kDegree);
    worst_alpha = std::max(worst_alpha,
                           (moving.ground_truth.frames[k].alpha - rest.ground_truth.frames[k].alpha)
                               .cwiseAbs()
                               .maxCoeff());
    moved = std::max(moved, (p.t - p0.t).norm());
  }
  EXPECT_LT(worst_t, 0.1);
  EXPECT_LT(worst_r, 0.05);
  EXPECT_LT(worst_alpha, 0.01);  // σ units
  EXPECT_GT(moved, 1.0);         // the head did move (σ = 2 mm per axis over 1.3 s)
  std::fprintf(stderr,
               "rest spread %.4f mm %.4f°; motion vs H∘P0 %.4f mm %.4f°, α %.5f; moved %.2f mm\n",
               spread_t, spread_r, worst_t, worst_r, worst_alpha, moved);
}

}  // namespace
}  // namespace plavis::speaker
