// Tests of the inversion of the shape model on 3D points (tracker/fit/inversion.h, thesis
// section 4.1.2.1): exact recovery, missing points, the ridge prior against its closed form,
// and the spread under noise against the linearised least-squares covariance.

#include "tracker/fit/inversion.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "tests/test_util.h"
#include "tests/tracker/fit/synthetic_model.h"

namespace plavis::tracker {
namespace {

using testing_fit::SyntheticModel;

Eigen::VectorXd TrueAlpha() {
  Eigen::VectorXd a(7);
  a << 1.2, -0.7, 0.4, 1.5, -1.1, 0.3, 0.8;
  return a;
}

RigidMotion TruePose() {
  RigidMotion m;
  m.t = Eigen::Vector3d(5, -3, 12);
  m.r = Eigen::Vector3d(0.05, -0.08, 0.03);
  return m;
}

/// The test's own forward model, from the formulas: R (X0 + M α) + t with R = Rz Ry Rx.
Eigen::Matrix3Xd Forward(const ShapeModel& model, const Eigen::VectorXd& x) {
  const Eigen::VectorXd flat = model.mean() + model.modes() * x.head(7);
  const Eigen::Matrix3Xd shape =
      Eigen::Map<const Eigen::Matrix3Xd>(flat.data(), 3, model.point_count());
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(x(12), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(x(11), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(x(10), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return (r * shape).colwise() + x.segment<3>(7);
}

Eigen::VectorXd Stack(const Eigen::VectorXd& alpha, const RigidMotion& pose) {
  Eigen::VectorXd x(13);
  x << alpha, pose.t, pose.r;
  return x;
}

InversionOptions NoPrior() {
  InversionOptions o;
  o.prior = 0;
  return o;
}

TEST(InvertShapeModel, RecoversParametersAndPoseExactly) {
  const ShapeModel model = SyntheticModel();
  const Eigen::Matrix3Xd observed = Forward(model, Stack(TrueAlpha(), TruePose()));
  const Inversion inv = InvertShapeModel(model, observed, nullptr, NoPrior());
  EXPECT_TRUE(testing::MatrixNear(inv.alpha, TrueAlpha(), 1e-6));
  EXPECT_TRUE(testing::MatrixNear(inv.pose.t, TruePose().t, 1e-6));
  EXPECT_TRUE(testing::MatrixNear(inv.pose.r, TruePose().r, 1e-6));
  EXPECT_LT(inv.rms_mm, 1e-6);
  EXPECT_EQ(inv.points, 80);
  // The next frame, warm-started from this one, also comes out exact.
  Eigen::VectorXd next = TrueAlpha();
  next(0) += 0.3;
  next(4) -= 0.2;
  const Inversion warm =
      InvertShapeModel(model, Forward(model, Stack(next, TruePose())), &inv, NoPrior());
  EXPECT_TRUE(testing::MatrixNear(warm.alpha, next, 1e-6));
  EXPECT_TRUE(testing::MatrixNear(warm.pose.r, TruePose().r, 1e-6));
}

TEST(InvertShapeModel, MissingPointsAreIgnored) {
  const ShapeModel model = SyntheticModel();
  Eigen::Matrix3Xd observed = Forward(model, Stack(TrueAlpha(), TruePose()));
  for (int i = 0; i < 80; i += 3) observed(i % 3, i) = std::nan("");  // 27 of 80 missing
  const Inversion inv = InvertShapeModel(model, observed, nullptr, NoPrior());
  EXPECT_EQ(inv.points, 80 - 27);
  EXPECT_TRUE(testing::MatrixNear(inv.alpha, TrueAlpha(), 1e-6));
  EXPECT_TRUE(testing::MatrixNear(inv.pose.t, TruePose().t, 1e-6));
  EXPECT_TRUE(testing::MatrixNear(inv.pose.r, TruePose().r, 1e-6));
}

TEST(InvertShapeModel, PriorMatchesTheRidgeClosedFormWithFixedPose) {
  const ShapeModel model = SyntheticModel();
  core::Rng rng(3);
  Eigen::VectorXd y = model.Synthesize(TrueAlpha());
  for (Eigen::Index k = 0; k < y.size(); ++k) y(k) += 0.5 * core::Gaussian(rng);
  InversionOptions o;
  o.estimate_pose = false;
  o.prior = 50;  // strong, so that it matters: ||M_k||² is about 150-900 mm² here
  const Inversion inv =
      InvertShapeModel(model, Eigen::Map<const Eigen::Matrix3Xd>(y.data(), 3, 80), nullptr, o);
  // Ridge regression: α = (MᵀM + λ I)⁻¹ Mᵀ (Y − X0).
  const Eigen::MatrixXd& m = model.modes();
  const Eigen::VectorXd expected = (m.transpose() * m + 50 * Eigen::MatrixXd::Identity(7, 7))
                                       .ldlt()
                                       .solve(m.transpose() * (y - model.mean()));
  EXPECT_TRUE(testing::MatrixNear(inv.alpha, expected, 1e-8));
  EXPECT_GT((expected - TrueAlpha()).norm(), 0.05);  // the prior did pull
  EXPECT_EQ(inv.pose.t, Eigen::Vector3d::Zero());
}

TEST(InvertShapeModel, NoiseSpreadIsThatOfLinearLeastSquares) {
  const ShapeModel model = SyntheticModel();
  const Eigen::VectorXd truth = Stack(TrueAlpha(), TruePose());
  // Jacobian of the test's forward model by central differences → covariance σ² (JᵀJ)⁻¹.
  Eigen::MatrixXd j(3 * 80, 13);
  for (int k = 0; k < 13; ++k) {
    Eigen::VectorXd hi = truth, lo = truth;
    hi(k) += 1e-6;
    lo(k) -= 1e-6;
    const Eigen::Matrix3Xd d = (Forward(model, hi) - Forward(model, lo)) / 2e-6;
    j.col(k) = Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
  }
  const double sigma = 0.1;
  const Eigen::VectorXd sd = (sigma * sigma * (j.transpose() * j).inverse()).diagonal().cwiseSqrt();
  core::Rng rng(11);
  Eigen::Matrix3Xd observed = Forward(model, truth);
  for (Eigen::Index k = 0; k < observed.size(); ++k)
    observed.data()[k] += sigma * core::Gaussian(rng);
  const Inversion inv = InvertShapeModel(model, observed, nullptr, NoPrior());
  const Eigen::VectorXd error = Stack(inv.alpha, inv.pose) - truth;
  for (int k = 0; k < 13; ++k) {
    EXPECT_LT(std::abs(error(k)), 4.5 * sd(k)) << "parameter " << k << " sd " << sd(k);
    EXPECT_LT(sd(k), 0.05) << k;  // σ/√points scale: 0.1 mm over 80 points
  }
  // E[rms²] = σ² (3m − 13) / m for m points and 13 unknowns; its relative spread ≈ 2.6 %.
  const double expected_rms = sigma * std::sqrt((3.0 * 80 - 13) / 80);
  EXPECT_NEAR(inv.rms_mm, expected_rms, 0.12 * expected_rms);
}

TEST(InvertShapeModel, BadInputIsReported) {
  const ShapeModel model = SyntheticModel();
  const auto message = [&](const Eigen::Matrix3Xd& observed, const Inversion* start,
                           InversionOptions o = {}) {
    try {
      InvertShapeModel(model, observed, start, o);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(Eigen::Matrix3Xd::Zero(3, 79), nullptr),
            "observed points: 79 columns for a model of 80 points");
  Eigen::Matrix3Xd two = Eigen::Matrix3Xd::Constant(3, 80, std::nan(""));
  two.col(0).setZero();
  two.col(5).setOnes();
  EXPECT_EQ(message(two, nullptr),
            "observed points: 2 present (columns without NaN), at least 3 needed to estimate "
            "the pose");
  Eigen::Matrix3Xd inf = Forward(model, Stack(TrueAlpha(), TruePose()));
  inf(1, 4) = INFINITY;
  EXPECT_EQ(message(inf, nullptr), "observed points: point 'p4' has an infinite coordinate");
  Inversion start;
  start.alpha = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(message(Forward(model, Stack(TrueAlpha(), TruePose())), &start),
            "inversion start: 3 parameter values for 7");
  InversionOptions bad;
  bad.prior = -1;
  EXPECT_EQ(message(Forward(model, Stack(TrueAlpha(), TruePose())), nullptr, bad),
            "inversion: prior = -1, expected a finite number >= 0");
}

}  // namespace
}  // namespace plavis::tracker
