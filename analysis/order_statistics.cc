#include "analysis/order_statistics.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t m = values.size();
  if (m % 2 == 1) return values[m / 2];
  return (values[m / 2 - 1] + values[m / 2]) / 2;
}

QuantilePosition Type7Position(std::size_t n, double p) {
  const double h = static_cast<double>(n - 1) * p;
  const auto j = static_cast<std::size_t>(std::floor(h));
  return {j, h - static_cast<double>(j)};
}

double Quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) throw core::InputError("quantile of no values");
  if (!(p >= 0 && p <= 1)) throw core::InputError(core::Format("quantile %g is outside [0, 1]", p));
  const auto [j, g] = Type7Position(sorted.size(), p);
  if (j + 1 >= sorted.size()) return sorted.back();
  return Type7Interpolate(sorted[j], sorted[j + 1], g);
}

BoxStats ComputeBoxStats(std::vector<double> values) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  if (values.empty()) throw core::InputError("box plot statistics of no finite value");
  std::sort(values.begin(), values.end());
  BoxStats b;
  b.n = values.size();
  b.q1 = Quantile(values, 0.25);
  b.median = Quantile(values, 0.5);
  b.q3 = Quantile(values, 0.75);
  const double reach = 1.5 * (b.q3 - b.q1);
  // A small relative slack so that a value on a fence computed with rounding stays inside.
  const double slack = 1e-12 * std::max({1.0, std::abs(b.q1), std::abs(b.q3)});
  const double low_fence = b.q1 - reach - slack, high_fence = b.q3 + reach + slack;
  b.whisker_low = b.q1;
  b.whisker_high = b.q3;
  for (double v : values) {
    if (v < low_fence || v > high_fence) {
      b.outliers.push_back(v);
    } else {
      b.whisker_low = std::min(b.whisker_low, v);
      b.whisker_high = std::max(b.whisker_high, v);
    }
  }
  return b;
}

}  // namespace plavis::analysis
