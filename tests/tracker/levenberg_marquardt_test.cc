// Direct tests of tracker/build's dense Levenberg-Marquardt (the calibration refinement and the
// rigid head fit use it), on problems whose minimum is derived by hand: a straight line fitted
// to three points, Rosenbrock's residual, an exponential decay fitted to exact data, the cost
// that never increases, and the iteration budget counted by the test's own callable.
#include "tracker/build/levenberg_marquardt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace plavis::tracker {
namespace {

using Linearise = std::function<void(const Eigen::VectorXd&, Eigen::VectorXd*, Eigen::MatrixXd*)>;

/// y = a + b t through (0, 1), (1, 3), (2, 4): the normal equations [3 3; 3 5] (a, b) = (8, 11)
/// give a = 7/6, b = 3/2; the residuals a + b t − y are 1/6, −1/3, 1/6, so ‖r‖² = 1/6.
TEST(LevenbergMarquardt, FitsAStraightLineToItsNormalEquationsSolution) {
  const Linearise line = [](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
    const double t[3] = {0, 1, 2}, y[3] = {1, 3, 4};
    r->resize(3);
    for (int i = 0; i < 3; ++i) (*r)(i) = x(0) + x(1) * t[i] - y[i];
    if (j) {
      j->resize(3, 2);
      for (int i = 0; i < 3; ++i) (*j)(i, 0) = 1, (*j)(i, 1) = t[i];
    }
  };
  const LevenbergMarquardtResult result = LevenbergMarquardt(line, Eigen::Vector2d(10, -10));
  constexpr double kLinearTolerance =
      1e-9;  // a linear problem: exact up to the damping's last step
  EXPECT_NEAR(result.x(0), 7.0 / 6.0, kLinearTolerance);
  EXPECT_NEAR(result.x(1), 1.5, kLinearTolerance);
  EXPECT_NEAR(result.cost, 1.0 / 6.0, kLinearTolerance);
}

/// Rosenbrock as residuals r = (10 (x₂ − x₁²), 1 − x₁): its only zero, and minimum, is (1, 1),
/// reached from the classic start (−1.2, 1).
TEST(LevenbergMarquardt, FindsRosenbrocksMinimum) {
  const Linearise rosenbrock = [](const Eigen::VectorXd& x, Eigen::VectorXd* r,
                                  Eigen::MatrixXd* j) {
    *r = Eigen::Vector2d(10 * (x(1) - x(0) * x(0)), 1 - x(0));
    if (j) {
      j->resize(2, 2);
      *j << -20 * x(0), 10, -1, 0;
    }
  };
  const LevenbergMarquardtResult result = LevenbergMarquardt(rosenbrock, Eigen::Vector2d(-1.2, 1));
  constexpr double kZeroResidualTolerance = 1e-6;
  EXPECT_NEAR(result.x(0), 1.0, kZeroResidualTolerance);
  EXPECT_NEAR(result.x(1), 1.0, kZeroResidualTolerance);
  EXPECT_LT(result.cost, 1e-12);
  EXPECT_GT(result.iterations, 1);
}

/// y = 2 e^(−0.5 t) sampled exactly at t = 0..4: the fit of (A, k) recovers (2, 0.5) from
/// (1, 1), with a cost of zero to rounding.
TEST(LevenbergMarquardt, RecoversAnExponentialDecayFromExactData) {
  std::vector<double> t, y;
  for (int i = 0; i < 5; ++i) t.push_back(i), y.push_back(2 * std::exp(-0.5 * i));
  const Linearise decay = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
    r->resize(5);
    if (j) j->resize(5, 2);
    for (int i = 0; i < 5; ++i) {
      const double e = std::exp(-x(1) * t[i]);
      (*r)(i) = x(0) * e - y[i];
      if (j) (*j)(i, 0) = e, (*j)(i, 1) = -x(0) * t[i] * e;
    }
  };
  const LevenbergMarquardtResult result = LevenbergMarquardt(decay, Eigen::Vector2d(1, 1));
  constexpr double kZeroResidualTolerance = 1e-7;
  EXPECT_NEAR(result.x(0), 2.0, kZeroResidualTolerance);
  EXPECT_NEAR(result.x(1), 0.5, kZeroResidualTolerance);
  EXPECT_LT(result.cost, 1e-14);
}

/// The budget: with max_iterations = 3 the Jacobian is asked for exactly three times (the
/// test counts them), and the returned cost is that of the returned point and not above the
/// start's (Rosenbrock's start costs 10² (1 − 1.44)² + 2.2² = 24.2).
TEST(LevenbergMarquardt, StopsAtItsIterationBudgetWithoutIncreasingTheCost) {
  int jacobians = 0;
  const Linearise rosenbrock = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r,
                                   Eigen::MatrixXd* j) {
    *r = Eigen::Vector2d(10 * (x(1) - x(0) * x(0)), 1 - x(0));
    if (j) {
      ++jacobians;
      j->resize(2, 2);
      *j << -20 * x(0), 10, -1, 0;
    }
  };
  LevenbergMarquardtOptions options;
  options.max_iterations = 3;
  const LevenbergMarquardtResult result =
      LevenbergMarquardt(rosenbrock, Eigen::Vector2d(-1.2, 1), options);
  EXPECT_EQ(result.iterations, 3);
  EXPECT_EQ(jacobians, 3);
  constexpr double kStartCost = 24.2;
  EXPECT_LT(result.cost, kStartCost);
  Eigen::VectorXd r;
  rosenbrock(result.x, &r, nullptr);
  EXPECT_DOUBLE_EQ(result.cost, r.squaredNorm());
}

/// A residual that is already zero at the start: no iteration, the start returned unchanged.
TEST(LevenbergMarquardt, ReturnsAnExactStartAtOnce) {
  const Linearise zero = [](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
    *r = Eigen::Vector2d(x(0) - 3, x(1) + 4);
    if (j) *j = Eigen::Matrix2d::Identity();
  };
  const LevenbergMarquardtResult result = LevenbergMarquardt(zero, Eigen::Vector2d(3, -4));
  EXPECT_EQ(result.iterations, 0);
  EXPECT_EQ(result.cost, 0);
  EXPECT_EQ(result.x(0), 3);
  EXPECT_EQ(result.x(1), -4);
}

}  // namespace
}  // namespace plavis::tracker
