// Tests of chapter 2's measures (tracker/appearance/appearance_statistics.h) on a synthetic
// case where every answer is known: orthogonal parameters (the columns of an 8 × 8 Hadamard
// matrix) drive disjoint groups of points.

#include "tracker/appearance/appearance_statistics.h"

#include <gtest/gtest.h>

#include <bit>

namespace plavis::tracker {
namespace {

// The data are small integers, exact in float, and the statistics are computed in double.
// Variances and scores up to about 4e4 from a regression or an eigen-decomposition: 1e-6 is far
// above their rounding; percentages, and a parameter's share that is exactly 0: 1e-9; a constant
// point's variance and the RMS of a few exact squares: 1e-12. The principal directions are
// floats: unit norm to float precision.
constexpr double kSolverTolerance = 1e-6;
constexpr double kPercentRounding = 1e-9;
constexpr double kExactRounding = 1e-12;
constexpr double kFloatNormTolerance = 1e-5;

/// α (8 samples × 7): columns 1..7 of the Hadamard matrix H(i, j) = (−1)^popcount(i & j): each
/// ±1 with mean 0 and variance 1, mutually orthogonal.
Eigen::MatrixXd Hadamard() {
  Eigen::MatrixXd a(8, 7);
  for (int i = 0; i < 8; ++i) {
    for (int j = 1; j < 8; ++j) a(i, j - 1) = std::popcount(unsigned(i & j)) % 2 ? -1 : 1;
  }
  return a;
}

/// 30 points × 8 components: component c of point 4k + r (k < 7, r < 4) is
/// (k + 1) · amp_r · (c + 1) · α_k with amp = 4, 3, 2, 1; points 28 and 29 are constant (5).
Eigen::MatrixXf Data(const Eigen::MatrixXd& alpha) {
  const double amp[] = {4, 3, 2, 1};
  Eigen::MatrixXf y = Eigen::MatrixXf::Constant(8, 240, 5);
  for (int k = 0; k < 7; ++k) {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 8; ++c)
        y.col(8 * (4 * k + r) + c) = ((k + 1) * amp[r] * (c + 1) * alpha.col(k)).cast<float>();
    }
  }
  return y;
}

TEST(AppearanceStatistics, ExplainedVarianceByEachParameter) {
  // Point 4k + r, component c: var = ((k + 1) amp_r (c + 1))², all of it explained by α_k.
  const Eigen::MatrixXd a = Hadamard();
  const ExplainedVariance e = ExplainedByEachParameter(a, Data(a), {});
  EXPECT_NEAR(e.total(8 * 5 + 2), std::pow(2 * 3 * 3, 2), kSolverTolerance);  // k = 1, r = 1, c = 2
  EXPECT_NEAR(e.per_parameter(1, 8 * 5 + 2), 324, kSolverTolerance);
  EXPECT_NEAR(e.per_parameter(0, 8 * 5 + 2), 0, kPercentRounding);
  EXPECT_NEAR(e.total(8 * 29), 0, kExactRounding);
}

TEST(AppearanceStatistics, TableTwoTwoShares) {
  // Total variance ∝ Σ_k (k + 1)² = 140: parameter k explains (k + 1)² / 140 of it, e.g.
  // 49 / 140 = 35 % for k = 6. A fit with half the true slopes leaves (y − y/2)²: SS_res =
  // SS_tot / 4, cumulative 75 %.
  const Eigen::MatrixXd a = Hadamard();
  const Eigen::MatrixXf y = Data(a);
  Eigen::MatrixXd half = Eigen::MatrixXd::Zero(8, 240);
  const double amp[] = {4, 3, 2, 1};
  for (int k = 0; k < 7; ++k) {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 8; ++c)
        half(1 + k, 8 * (4 * k + r) + c) = 0.5 * (k + 1) * amp[r] * (c + 1);
    }
  }
  half.block(0, 8 * 28, 1, 16).setConstant(5);
  const VarianceTable t = VarianceExplained(a, y, {}, half);
  for (int k = 0; k < 7; ++k)
    EXPECT_NEAR(t.per_parameter_percent[k], 100.0 * (k + 1) * (k + 1) / 140, kPercentRounding);
  EXPECT_NEAR(t.cumulative_percent, 75, kPercentRounding);
}

TEST(AppearanceStatistics, EigenVisemesOfOrthogonalModes) {
  // Seven orthogonal modes with variances ∝ (k + 1)²: the components come out as 35, 25.714,
  // 17.857, 11.429, 6.429, 2.857, 0.714 % and no more (rank 7).
  const Eigen::MatrixXd a = Hadamard();
  const EigenVisemes e = PrincipalComponents(Data(a), {}, 8);
  const double expected[] = {49, 36, 25, 16, 9, 4, 1, 0};
  double cumulative = 0;
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(e.percent[k], 100 * expected[k] / 140, kSolverTolerance) << k;
    cumulative += 100 * expected[k] / 140;
    EXPECT_NEAR(e.cumulative_percent[k], cumulative, kSolverTolerance);
  }
  // The first direction is parameter 7's group, unit norm.
  EXPECT_NEAR(e.directions.col(0).norm(), 1, kFloatNormTolerance);
  EXPECT_NEAR(e.directions.col(0).segment(8 * 24, 32).norm(), 1, kFloatNormTolerance);
  EXPECT_EQ(e.responses, 240);
}

TEST(AppearanceStatistics, PointSelectionKeepsTheBestOfEachParameter) {
  // Each parameter's best two points are 4k (amp 4) and 4k + 1 (amp 3): 14 points.
  const Eigen::MatrixXd a = Hadamard();
  const ExplainedVariance e = ExplainedByEachParameter(a, Data(a), {});
  const PointSelection s = SelectPoints(e, 8, std::vector<std::uint8_t>(30, 1), 2);
  std::vector<int> expected;
  for (int k = 0; k < 7; ++k) expected.insert(expected.end(), {4 * k, 4 * k + 1});
  EXPECT_EQ(s.points, expected);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(s.per_parameter[k], (std::vector<int>{4 * k, 4 * k + 1}));
  // Score = Σ_c ((k + 1) amp (c + 1))² = (k + 1)² amp² · 204.
  EXPECT_NEAR(s.scores(2, 8), 9 * 16 * 204, kSolverTolerance);
  // Point 4 not a candidate: parameter 1 takes 5 and 6 instead.
  std::vector<std::uint8_t> candidate(30, 1);
  candidate[4] = 0;
  const PointSelection t = SelectPoints(e, 8, candidate, 2);
  EXPECT_EQ(t.per_parameter[1], (std::vector<int>{5, 6}));
}

TEST(AppearanceStatistics, RmsPerSampleOverPresentValues) {
  Eigen::MatrixXf y(2, 3);
  y << 1, 2, 3, 4, 6, 8;
  PresenceMask present(2, 3);
  present << 1, 1, 0, 1, 0, 1;
  Eigen::RowVectorXf reference(3);
  reference << 0, 0, 0;
  const std::vector<double> rms = RmsPerSample(y, present, reference);
  EXPECT_NEAR(rms[0], std::sqrt((1 + 4) / 2.0), kExactRounding);
  EXPECT_NEAR(rms[1], std::sqrt((16 + 64) / 2.0), kExactRounding);
}

}  // namespace
}  // namespace plavis::tracker
