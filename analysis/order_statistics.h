#pragma once
// Order statistics shared by the analysis and its figures: the median, R's type-7 quantile
// (one interpolation rule for the sorted and the selection-based versions) and the numbers of a
// Tukey box.

#include <cstddef>
#include <vector>

namespace plavis::analysis {

/// R's median(): the middle value of `values`, or the mean of the two middle values for an even
/// count, as (a + b) / 2. `values` must not be empty.
double Median(std::vector<double> values);

/// Where R's quantile(type = 7) falls between order statistics: for n sorted values
/// x_0..x_{n-1} and p in [0, 1], h = (n − 1) p; the p-quantile interpolates between x_j and
/// x_{j+1}, j = ⌊h⌋, with weight g = h − j.
struct QuantilePosition {
  std::size_t j = 0;
  double g = 0;
};
QuantilePosition Type7Position(std::size_t n, double p);

/// The type-7 interpolation x_j + g (x_{j+1} − x_j); `upper` is x_{j+1}, or x_j itself when
/// j = n − 1 (p = 1). The arithmetic differs from R's (1 − g) x_j + g x_{j+1} in the last bit
/// for about one value in seven (a relative 4e-16 at most), never by more.
inline double Type7Interpolate(double lower, double upper, double g) {
  return lower + g * (upper - lower);
}

/// R's quantile(x, p, type = 7) of already sorted, finite values; p in [0, 1]. Throws
/// core::InputError for no values or p outside [0, 1].
double Quantile(const std::vector<double>& sorted, double p);

/// A box's numbers: quartiles by Quantile (R's type 7), whiskers at the most extreme data
/// within 1.5 IQR of the box (Tukey), points beyond them as outliers. R's boxplot() takes its
/// hinges from fivenum() instead, which differ from type-7 quartiles for some n (n = 6: hinges
/// x_1, x_4; type 7: x_1 + 0.25 (x_2 − x_1), x_3 + 0.75 (x_4 − x_3)).
struct BoxStats {
  std::size_t n = 0;
  double q1 = 0, median = 0, q3 = 0;
  double whisker_low = 0, whisker_high = 0;
  std::vector<double> outliers;  ///< ascending
};
/// Box numbers of the finite values (NaN and infinities are left out, as R's boxplot does
/// with NA). Throws core::InputError when no finite value is left.
BoxStats ComputeBoxStats(std::vector<double> values);

}  // namespace plavis::analysis
