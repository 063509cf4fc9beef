// Tests of the ground-truth trajectory (tracker/fit/ground_truth.h): the binomial filter on
// constants, ramps and impulses, and frames inverted then smoothed.

#include "tracker/fit/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "tests/test_util.h"
#include "tests/tracker/fit/synthetic_model.h"

namespace plavis::tracker {
namespace {

// A frame rate from times k / 50 in double: double rounding only.
constexpr double kDoubleRounding_hz = 1e-9;
// Levenberg-Marquardt stops when the squared cost falls by less than 1e-12 of itself
// (tracker/build/levenberg_marquardt.h): parameters to about √1e-12 = 1e-6 (σ), an RMS residual
// to 1e-5 mm.
constexpr double kLmTolerance = 1e-6;
constexpr double kLmCostTolerance_mm = 1e-5;

SmoothingOptions Binomial4() {
  SmoothingOptions o;
  o.half_width = 2;
  return o;
}

TEST(Smoothing, TapsAreTheBinomialRow) {
  const std::vector<double> expected = {1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0};
  EXPECT_EQ(BinomialTaps(2), expected);
  EXPECT_EQ(BinomialTaps(1), (std::vector<double>{0.25, 0.5, 0.25}));
  EXPECT_EQ(BinomialTaps(0), (std::vector<double>{1.0}));
}

TEST(Smoothing, ConstantAndRampPassUnchangedUpToTheEnds) {
  Eigen::MatrixXd series(9, 2);
  for (int k = 0; k < 9; ++k) series.row(k) << 3.5, -2.0 + 0.75 * k;
  EXPECT_TRUE(testing::MatrixNear(SmoothSeries(series, {}), series, 1e-12));
  EXPECT_TRUE(testing::MatrixNear(SmoothSeries(series, Binomial4()), series, 1e-12));
  // A series shorter than the kernel reflects more than once, still a ramp.
  EXPECT_TRUE(
      testing::MatrixNear(SmoothSeries(series.topRows(2), Binomial4()), series.topRows(2), 1e-12));
}

TEST(Smoothing, ImpulseGivesTheTapsAndEndSamplesAreKept) {
  Eigen::MatrixXd impulse = Eigen::MatrixXd::Zero(21, 1);
  impulse(10, 0) = 1;
  const Eigen::MatrixXd out = SmoothSeries(impulse, Binomial4());
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(21, 1);
  expected.block(8, 0, 5, 1) << 1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0;
  EXPECT_TRUE(testing::MatrixNear(out, expected, 1e-15));
  // At an end sample: point reflection keeps it (x[0] = 1 → 1; the next one gets
  // (1·(2·1 − 0) + 4·1 + 6·0 + 4·0 + 1·0)/16 at index 1 = 6/16).
  Eigen::MatrixXd first = Eigen::MatrixXd::Zero(21, 1);
  first(0, 0) = 1;
  const Eigen::MatrixXd f = SmoothSeries(first, Binomial4());
  EXPECT_DOUBLE_EQ(f(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(f(1, 0), 6 / 16.0);
  EXPECT_DOUBLE_EQ(f(2, 0), 1 / 16.0);
  SmoothingOptions none;
  none.half_width = 0;
  EXPECT_EQ(SmoothSeries(impulse, none), impulse);
  // The default, [1 2 1] / 4.
  const Eigen::MatrixXd d = SmoothSeries(impulse, {});
  EXPECT_DOUBLE_EQ(d(9, 0), 0.25);
  EXPECT_DOUBLE_EQ(d(10, 0), 0.5);
  EXPECT_DOUBLE_EQ(d(11, 0), 0.25);
  EXPECT_EQ(d.sum(), 1.0);
}

TEST(GroundTruthTrajectory, RampOfParametersComesBackExactly) {
  const ShapeModel model = testing_fit::SyntheticModel();
  std::vector<Eigen::Matrix3Xd> frames;
  std::vector<Eigen::VectorXd> alphas;
  RigidMotion pose;
  pose.t = Eigen::Vector3d(2, 1, -4);
  pose.r = Eigen::Vector3d(0.02, 0.1, -0.05);
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd a(7);
    for (int p = 0; p < 7; ++p) a(p) = -1.0 + 0.1 * k * (p % 2 == 0 ? 1 : -0.5);
    alphas.push_back(a);
    frames.push_back((pose.Rotation() * model.SynthesizePoints(a)).colwise() + pose.t);
  }
  SmoothingOptions o;
  o.inversion.prior = 0;
  const Trajectory t = GroundTruthTrajectory(model, frames, 50, o);
  EXPECT_EQ(t.parameters, kParameterNames);
  ASSERT_EQ(t.frames.size(), 20u);
  EXPECT_NEAR(t.FrameRate(), 50, kDoubleRounding_hz);
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(t.frames[k].frame, k);
    EXPECT_DOUBLE_EQ(t.frames[k].time_s, k / 50.0);
    EXPECT_TRUE(testing::MatrixNear(t.frames[k].alpha, alphas[k], 1e-6)) << k;
    EXPECT_TRUE(testing::MatrixNear(t.frames[k].pose.r, pose.r, 1e-6)) << k;
    EXPECT_LT(t.frames[k].cost, 1e-5) << k;
    EXPECT_GT(t.frames[k].evals, 0);
  }
}

TEST(GroundTruthTrajectory, OneFrameOffGivesTheTapsAndItsResidual) {
  const ShapeModel model = testing_fit::SyntheticModel();
  const Eigen::VectorXd base = Eigen::VectorXd::Constant(7, 0.5);
  std::vector<Eigen::Matrix3Xd> frames(11, model.SynthesizePoints(base));
  Eigen::VectorXd bump = base;
  bump(0) += 1;  // jaw1 one σ higher on frame 5 only
  frames[5] = model.SynthesizePoints(bump);
  SmoothingOptions o = Binomial4();
  o.inversion.prior = 0;
  const Trajectory t = GroundTruthTrajectory(model, frames, 50, o);
  const double taps[11] = {0, 0, 0, 1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0, 0, 0, 0};
  for (int k = 0; k < 11; ++k) EXPECT_NEAR(t.frames[k].alpha(0), 0.5 + taps[k], kLmTolerance) << k;
  // Frame 5 is delivered 10/16 σ below what was observed: its residual is 10/16 of the bump's
  // RMS displacement over the points, ||M_jaw1|| / √N.
  const double bump_rms = model.modes().col(0).norm() / std::sqrt(80.0);
  EXPECT_NEAR(t.frames[5].cost, 10 / 16.0 * bump_rms, kLmCostTolerance_mm);
}

TEST(GroundTruthTrajectory, BadFramesNameTheFrame) {
  const ShapeModel model = testing_fit::SyntheticModel();
  std::vector<Eigen::Matrix3Xd> frames(3, model.SynthesizePoints(Eigen::VectorXd::Zero(7)));
  frames[2].setConstant(std::nan(""));
  try {
    GroundTruthTrajectory(model, frames, 50);
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "ground truth: frame 2: observed points: 0 present (columns without NaN), at "
              "least 3 needed to estimate the pose");
  }
  EXPECT_THROW(GroundTruthTrajectory(model, {}, 50), core::InputError);
  EXPECT_THROW(GroundTruthTrajectory(model, frames, 0), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
