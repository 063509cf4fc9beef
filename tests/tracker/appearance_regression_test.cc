// Tests of the robust multilinear regression (tracker/appearance/robust_regression.h): a
// known linear law recovered despite injected outliers, missing samples, the fallbacks.

#include "tracker/appearance/robust_regression.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace plavis::tracker {
namespace {

// The responses are floats (relative precision 6e-8, values of order 10): the exact law is
// itself known to about 1e-6 only; 1e-4 leaves room for the conditioning of the fit.
constexpr double kFloatDataTolerance = 1e-4;

/// n samples of 3 parameters (a fixed pseudo-random design) with an intercept column.
Eigen::MatrixXd DesignOf(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd x(n, 4);
  for (int i = 0; i < n; ++i) x.row(i) << 1, g(rng), g(rng), g(rng);
  return x;
}

TEST(RobustRegression, RecoversALinearLawDespiteOutliers) {
  // y = 3 + 2 a1 − a2 + 0.5 a3 exactly, then 10 of 60 samples moved by +40 … +85: the
  // biweight gives them weight 0 (their residuals are far beyond 4.685 s), so the law comes
  // back exactly, while ordinary least squares is pulled away.
  const Eigen::MatrixXd x = DesignOf(60, 7);
  const Eigen::Vector4d law(3, 2, -1, 0.5);
  Eigen::MatrixXf y = (x * law).cast<float>();
  for (int i = 0; i < 10; ++i) y(3 + 5 * i, 0) += 40.f + 5.f * i;
  RobustRegressionOptions o;
  const RobustRegressionResult fit = FitRobustRegression(x, y, {}, o);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(fit.beta(k, 0), law(k), kFloatDataTolerance) << k;
  o.max_iterations = 0;  // the OLS start
  const RobustRegressionResult ols = FitRobustRegression(x, y, {}, o);
  EXPECT_GT(std::abs(ols.beta(0, 0) - 3), 5.0);  // the outliers' mean shift: 10 × 62.5 / 60
}

TEST(RobustRegression, NoisyLawWithinItsStandardError) {
  // Gaussian noise σ = 0.1 on 200 samples: each slope's standard error is about
  // 0.1 / sqrt(200) = 0.007; 5 gross outliers (+100) do not move the robust fit beyond 4 of them.
  const Eigen::MatrixXd x = DesignOf(200, 11);
  const Eigen::Vector4d law(-1, 0.25, 4, -2);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.1);
  Eigen::MatrixXf y(200, 1);
  for (int i = 0; i < 200; ++i) y(i, 0) = static_cast<float>(x.row(i).dot(law) + noise(rng));
  for (int i = 0; i < 5; ++i) y(40 * i, 0) += 100;
  for (const auto weight :
       {RobustRegressionOptions::Weight::kTukey, RobustRegressionOptions::Weight::kHuber}) {
    RobustRegressionOptions o;
    o.weight = weight;
    const RobustRegressionResult fit = FitRobustRegression(x, y, {}, o);
    // Huber keeps a bounded influence of the outliers: a looser bound.
    const double bound = weight == RobustRegressionOptions::Weight::kTukey ? 0.03 : 0.1;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(fit.beta(k, 0), law(k), bound) << k;
  }
}

TEST(RobustRegression, MissingSamplesAreLeftOut) {
  // Response 0: the law on the present samples, garbage (1e6) on the missing ones; response 1:
  // only 3 present samples (fewer than the 4 coefficients): their median, no slopes; response
  // 2: none present: zeros.
  const Eigen::MatrixXd x = DesignOf(30, 5);
  const Eigen::Vector4d law(10, -3, 1, 2);
  Eigen::MatrixXf y(30, 3);
  Eigen::Matrix<std::uint8_t, -1, -1> present = Eigen::Matrix<std::uint8_t, -1, -1>::Ones(30, 3);
  for (int i = 0; i < 30; ++i) {
    y(i, 0) = static_cast<float>(x.row(i).dot(law));
    y(i, 1) = static_cast<float>(i);
    y(i, 2) = 5;
    present(i, 1) = i < 3;
    present(i, 2) = 0;
    if (i % 4 == 1) y(i, 0) = 1e6f, present(i, 0) = 0;
  }
  const RobustRegressionResult fit = FitRobustRegression(x, y, present);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(fit.beta(k, 0), law(k), kFloatDataTolerance);
  EXPECT_EQ(fit.samples(0), 22);
  EXPECT_DOUBLE_EQ(fit.beta(0, 1), 1.0);  // median of 0, 1, 2
  EXPECT_DOUBLE_EQ(fit.beta(1, 1), 0.0);
  EXPECT_EQ(fit.samples(2), 0);
  EXPECT_DOUBLE_EQ(fit.beta(0, 2), 0.0);
}

TEST(RobustRegression, RejectsBadInput) {
  const Eigen::MatrixXd x = DesignOf(10, 1);
  EXPECT_THROW(FitRobustRegression(x, Eigen::MatrixXf::Zero(9, 1)), core::InputError);
  Eigen::MatrixXd no_intercept = x;
  no_intercept(0, 0) = 2;
  EXPECT_THROW(FitRobustRegression(no_intercept, Eigen::MatrixXf::Zero(10, 1)), core::InputError);
  RobustRegressionOptions o;
  o.tukey_c = 0;
  EXPECT_THROW(FitRobustRegression(x, Eigen::MatrixXf::Zero(10, 1), {}, o), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
