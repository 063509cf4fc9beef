// Tests of the Levenberg-Marquardt wrapper (tracker/track/minpack_lm.h) on problems
// whose minimum is derived by hand: a straight line fitted to three points (normal equations
// in the comments), Rosenbrock's residual (minimum at (1, 1)), a residual undefined beyond a
// bound, the evaluation budget counted by the test's own callable, and the options' checks.
#include "tracker/track/minpack_lm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace plavis::tracker {
namespace {

// Where the solver stops on the straight line (ftol = 1e-12 on ‖r‖²).
constexpr double kLineFitX = 1e-7;
// ‖r‖² = 1/6 at that stop.
constexpr double kLineFitNorm = 1e-10;
// Where the solver stops on Rosenbrock's valley (ftol = xtol = 1e-14, finite differences).
constexpr double kRosenbrockX = 1e-5;
// ‖r‖² of the returned x recomputed: a sum of two squares up to 24.2.
constexpr double kRecomputedNorm = 1e-12;

/// y = a + b t through (0, 1), (1, 3), (2, 4): the normal equations [3 3; 3 5] (a, b) =
/// (Σy, Σty) = (8, 11) give a = (40 − 33) / 6 = 7/6, b = (33 − 24) / 6 = 3/2; the residuals
/// a + b t − y are 1/6, −1/3, 1/6, so ‖r‖² = (1 + 4 + 1) / 36 = 1/6.
TEST(MinpackLm, FitsAStraightLineToItsNormalEquationsSolution) {
  int calls = 0;
  auto line = [&](const double* x, double* r) {
    ++calls;
    const double t[3] = {0, 1, 2}, y[3] = {1, 3, 4};
    for (int i = 0; i < 3; ++i) r[i] = x[0] + x[1] * t[i] - y[i];
  };
  MinpackLmOptions o;
  o.difference_step = 1e-3;  // exact for a linear residual, up to rounding
  o.ftol = 1e-12;
  MinpackLm solver(2, 3, o);
  const MinpackLmResult res = solver.Minimize(line, Eigen::Vector2d(0, 0));
  EXPECT_NEAR(res.x[0], 7.0 / 6, kLineFitX);
  EXPECT_NEAR(res.x[1], 1.5, kLineFitX);
  EXPECT_NEAR(res.squared_norm, 1.0 / 6, kLineFitNorm);
  EXPECT_EQ(res.stop, MinpackLmStop::kConverged);
  // Every call of the residual is counted, the Jacobians' 2 each included.
  EXPECT_EQ(res.evaluations, calls);
  EXPECT_GE(res.evaluations, 1 + 2 * res.jacobians + 1);
  EXPECT_GE(res.jacobians, 1);
}

/// Rosenbrock as least squares: r = (10 (x₂ − x₁²), 1 − x₁), ½‖r‖² = ½ f(x), zero at (1, 1)
/// only; from (−1.2, 1), r = (10 (1 − 1.44), 2.2) = (−4.4, 2.2), ‖r‖² = 24.2.
void Rosenbrock(const double* x, double* r) {
  r[0] = 10 * (x[1] - x[0] * x[0]);
  r[1] = 1 - x[0];
}

TEST(MinpackLm, FindsRosenbrocksMinimum) {
  MinpackLmOptions o;
  o.difference_step = 1e-7;
  o.ftol = 1e-14;
  o.xtol = 1e-14;
  MinpackLm solver(2, 2, o);
  const MinpackLmResult res = solver.Minimize(Rosenbrock, Eigen::Vector2d(-1.2, 1));
  EXPECT_NEAR(res.x[0], 1, kRosenbrockX);
  EXPECT_NEAR(res.x[1], 1, kRosenbrockX);
  EXPECT_LT(res.squared_norm, 1e-10);
  EXPECT_LE(res.evaluations, 1000);
  // The same solver again (a tracker calls it once per frame): the same answer.
  const MinpackLmResult again = solver.Minimize(Rosenbrock, Eigen::Vector2d(-1.2, 1));
  EXPECT_EQ(again.x, res.x);
  EXPECT_EQ(again.evaluations, res.evaluations);
}

TEST(MinpackLm, NeverExceedsItsBudgetAndKeepsTheBestAcceptedPoint) {
  for (int budget : {4, 5, 6, 7, 9}) {
    int calls = 0;
    auto counted = [&](const double* x, double* r) {
      ++calls;
      Rosenbrock(x, r);
    };
    MinpackLmOptions o;
    o.max_evaluations = budget;
    o.ftol = 0;
    o.xtol = 0;
    MinpackLm solver(2, 2, o);
    const MinpackLmResult res = solver.Minimize(counted, Eigen::Vector2d(-1.2, 1));
    EXPECT_LE(calls, budget) << budget;
    EXPECT_EQ(res.evaluations, calls) << budget;
    EXPECT_EQ(res.stop, MinpackLmStop::kMaxEvaluations) << budget;
    double r[2];
    Rosenbrock(res.x.data(), r);
    EXPECT_NEAR(res.squared_norm, r[0] * r[0] + r[1] * r[1], kRecomputedNorm) << budget;
    EXPECT_LE(res.squared_norm, 24.2 + 1e-12) << budget;
  }
}

/// r(x) = x − 2 for x < 1, undefined (+∞) beyond: the minimum over the defined part is
/// approached from below 1 and never crossed; from x = 0, ‖r‖² = 4.
TEST(MinpackLm, NeverAcceptsAPointWithNonFiniteResiduals) {
  auto bounded = [](const double* x, double* r) {
    r[0] = x[0] < 1 ? x[0] - 2 : std::numeric_limits<double>::infinity();
  };
  MinpackLmOptions o;
  o.difference_step = 1e-4;
  MinpackLm solver(1, 1, o);
  const MinpackLmResult res = solver.Minimize(bounded, Eigen::VectorXd::Zero(1));
  EXPECT_LT(res.x[0], 1);
  EXPECT_TRUE(std::isfinite(res.squared_norm));
  EXPECT_NEAR(res.squared_norm, (res.x[0] - 2) * (res.x[0] - 2), kRecomputedNorm);
  EXPECT_LT(res.squared_norm, 4);
  // Not finite at the start: nothing to minimise, the start returned.
  const MinpackLmResult none = solver.Minimize(bounded, Eigen::VectorXd::Constant(1, 3));
  EXPECT_EQ(none.stop, MinpackLmStop::kNotFinite);
  EXPECT_EQ(none.x[0], 3);
  EXPECT_EQ(none.evaluations, 1);
}

TEST(MinpackLm, RejectsBadOptionsNamingThem) {
  auto message = [](MinpackLmOptions o, int n) {
    try {
      o.Check(n);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  MinpackLmOptions o;
  EXPECT_EQ(message(o, 13), "no error");
  o.ftol = -1;
  EXPECT_NE(message(o, 2).find("'ftol'"), std::string::npos);
  o = {};
  o.xtol = std::nan("");
  EXPECT_NE(message(o, 2).find("'xtol'"), std::string::npos);
  o = {};
  o.initial_step_bound = 0;
  EXPECT_NE(message(o, 2).find("'initial_step_bound'"), std::string::npos);
  o = {};
  o.max_evaluations = 14;  // 13 unknowns: the start, a Jacobian of 13 and a step need 15
  EXPECT_NE(message(o, 13).find("'max_evaluations'"), std::string::npos);
  EXPECT_NE(message(o, 13).find("≥ 15"), std::string::npos);
  o = {};
  o.difference_steps = {0.1, 0.1};
  EXPECT_NE(message(o, 3).find("'difference_steps'"), std::string::npos);
  o.difference_steps = {0.1, 0, 0.1};
  EXPECT_NE(message(o, 3).find("≠ 0"), std::string::npos);
  EXPECT_THROW(MinpackLm(0, 3), core::InputError);
  EXPECT_THROW(MinpackLm(3, 2), core::InputError);  // fewer residuals than unknowns
}

TEST(TrackingDifferenceSteps, AreAlphaThenMillimetresThenRadians) {
  const std::vector<double> s = TrackingDifferenceSteps{}.Steps(7, true);
  ASSERT_EQ(s.size(), 13u);
  EXPECT_EQ(s[0], 0.01);
  EXPECT_EQ(s[6], 0.01);
  EXPECT_EQ(s[7], 0.02);
  EXPECT_DOUBLE_EQ(s[12], 0.02 * 3.141592653589793 / 180);
  EXPECT_EQ(TrackingDifferenceSteps{}.Steps(7, false).size(), 7u);
}

}  // namespace
}  // namespace plavis::tracker
