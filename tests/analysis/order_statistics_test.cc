#include "analysis/order_statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace plavis::analysis {
namespace {

// R: median(c(3, 1, 2)) = 2, median(c(4, 1, 3, 2)) = 2.5, median(c(0.1, 0.7, 0.2, 0.4)) =
// 0.30000000000000004 (the mean of 0.2 and 0.4 in doubles, printed with %.17g).
TEST(Median, MiddleValueOrMeanOfTheTwoMiddleOnes) {
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(Median({0.1, 0.7, 0.2, 0.4}), 0.30000000000000004);
  EXPECT_EQ(Median({5}), 5);
}

// h = (n − 1) p: n = 6, p = 0.5 → h = 2.5 (j 2, g 0.5); p = 1 → the last value, g = 0.
TEST(Type7Position, OrderStatisticAndWeight) {
  EXPECT_EQ(Type7Position(6, 0.5).j, 2u);
  EXPECT_DOUBLE_EQ(Type7Position(6, 0.5).g, 0.5);
  EXPECT_EQ(Type7Position(6, 1).j, 5u);
  EXPECT_EQ(Type7Position(6, 1).g, 0);
  EXPECT_EQ(Type7Position(6, 0).j, 0u);
  EXPECT_EQ(Type7Interpolate(2, 3, 0.25), 2.25);
}

// R: quantile(c(1, 2, 3, 4, 7, 10)) gives 2.25, 3.5, 6.25 for the quartiles (type 7):
// h = 5 p; Q1 = x[1] + 0.25 (x[2] − x[1]) = 2.25, median = x[2] + 0.5 (x[3] − x[2]) = 3.5,
// Q3 = x[3] + 0.75 (x[4] − x[3]) = 6.25 (0-based). R's fivenum() hinges would be 2 and 7.
TEST(Quantile, FollowsRType7ByHand) {
  const std::vector<double> x = {1, 2, 3, 4, 7, 10};
  EXPECT_DOUBLE_EQ(Quantile(x, 0.25), 2.25);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 3.5);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.75), 6.25);
  EXPECT_DOUBLE_EQ(Quantile(x, 0), 1);
  EXPECT_DOUBLE_EQ(Quantile(x, 1), 10);
  EXPECT_DOUBLE_EQ(Quantile({5}, 0.3), 5);
  EXPECT_THROW(Quantile({}, 0.5), core::InputError);
  EXPECT_THROW(Quantile(x, 1.5), core::InputError);
}

// c(1, 2, 3, 4, 7, 10, 30): h = 6 p, Q1 = 2.5, median 4, Q3 = 8.5 (R: quantile and
// boxplot.stats agree); IQR 6, fences 2.5 − 9 and 8.5 + 9 = 17.5: whiskers 1 and 10, 30 is out.
TEST(BoxStats, QuartilesWhiskersAndOutliersByHand) {
  const BoxStats b = ComputeBoxStats({7, 1, 30, 3, 2, 10, 4, std::nan("")});
  EXPECT_EQ(b.n, 7u);
  EXPECT_DOUBLE_EQ(b.q1, 2.5);
  EXPECT_DOUBLE_EQ(b.median, 4);
  EXPECT_DOUBLE_EQ(b.q3, 8.5);
  EXPECT_DOUBLE_EQ(b.whisker_low, 1);
  EXPECT_DOUBLE_EQ(b.whisker_high, 10);
  EXPECT_EQ(b.outliers, std::vector<double>{30});
  // A value exactly on the fence (8.5 + 9 = 17.5) is inside, as in R.
  const BoxStats fence = ComputeBoxStats({1, 2, 3, 4, 7, 10, 17.5});
  EXPECT_TRUE(fence.outliers.empty());
  EXPECT_DOUBLE_EQ(fence.whisker_high, 17.5);
  EXPECT_THROW(ComputeBoxStats({std::nan("")}), core::InputError);
}

// x_i = (37 i mod 101) / 7 for i = 1..50; R 4.2.2: quantile(x, c(0.025, 0.1, 0.5, 0.9,
// 0.975)) printed with %.17g (the percentiles the bootstrap intervals take).
TEST(Quantile, MatchesRAtTheBootstrapPercentiles) {
  std::vector<double> x;
  for (int i = 1; i <= 50; ++i) x.push_back(static_cast<double>((i * 37) % 101) / 7);
  std::sort(x.begin(), x.end());
  EXPECT_DOUBLE_EQ(Quantile(x, 0.025), 0.52500000000000002);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.1), 1.6857142857142857);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 7.0714285714285712);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.9), 12.9);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.975), 13.824999999999999);
}

}  // namespace
}  // namespace plavis::analysis
