#include "tracker/appearance/robust_regression.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

namespace {

constexpr int kMaxCoefficients = 16;
using SmallMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCoefficients, kMaxCoefficients>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCoefficients, 1>;

double Median(std::vector<double>& v, std::size_t n) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(v.begin(), mid, v.begin() + static_cast<std::ptrdiff_t>(n));
  if (n % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(v.begin(), mid);
  return 0.5 * (lower + upper);
}

/// Per-response work space, allocated once.
struct Workspace {
  std::vector<int> rows;        // present samples
  std::vector<double> values;   // their responses
  std::vector<double> weights;  // IRLS weights
  std::vector<double> scratch;  // |residuals|
  std::vector<double> sorted;   // a copy of them for the median
};

using Design = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Weighted least squares over the present rows; false when the system is singular.
bool Solve(const Design& x, const Workspace& ws, std::size_t count, SmallVector* beta) {
  const Eigen::Index p = x.cols();
  SmallMatrix a = SmallMatrix::Zero(p, p);
  SmallVector b = SmallVector::Zero(p);
  for (std::size_t k = 0; k < count; ++k) {
    const double w = ws.weights[k];
    if (w == 0) continue;
    const auto row = x.row(ws.rows[k]);
    a.noalias() += w * row.transpose() * row;
    b.noalias() += (w * ws.values[k]) * row.transpose();
  }
  const Eigen::LDLT<SmallMatrix> ldlt(a);
  if (ldlt.info() != Eigen::Success ||
      !(ldlt.vectorD().minCoeff() > 1e-12 * a.diagonal().maxCoeff()))
    return false;
  *beta = ldlt.solve(b);
  return beta->allFinite();
}

double Weight(double u, const RobustRegressionOptions& o) {
  if (o.weight == RobustRegressionOptions::Weight::kTukey) {
    const double v = u / o.tukey_c;
    return std::abs(v) < 1 ? (1 - v * v) * (1 - v * v) : 0.0;
  }
  const double v = std::abs(u) / o.huber_k;
  return v <= 1 ? 1.0 : 1.0 / v;
}

/// IRLS for one response; returns the iterations spent.
int FitOne(const Design& x, Workspace& ws, std::size_t count, const RobustRegressionOptions& o,
           SmallVector* beta) {
  const Eigen::Index p = x.cols();
  std::fill(ws.weights.begin(), ws.weights.begin() + static_cast<std::ptrdiff_t>(count), 1.0);
  if (!Solve(x, ws, count, beta)) {
    // Rank-deficient design over the present samples: the median, no slopes.
    for (std::size_t k = 0; k < count; ++k) ws.scratch[k] = ws.values[k];
    *beta = SmallVector::Zero(p);
    (*beta)(0) = Median(ws.scratch, count);
    return 0;
  }
  double level = 0;
  for (std::size_t k = 0; k < count; ++k) level += std::abs(ws.values[k]);
  const double scale_floor = 1e-9 * (level / static_cast<double>(count) + 1);
  int iteration = 0;
  while (iteration < o.max_iterations) {
    ++iteration;
    for (std::size_t k = 0; k < count; ++k) {
      ws.scratch[k] = std::abs(ws.values[k] - x.row(ws.rows[k]).dot(*beta));
    }
    // Weights from the residuals scaled by 1.4826 × their median absolute value (MAD).
    std::copy_n(ws.scratch.begin(), count, ws.sorted.begin());
    const double scale = std::max(1.4826 * Median(ws.sorted, count), scale_floor);
    for (std::size_t k = 0; k < count; ++k) ws.weights[k] = Weight(ws.scratch[k] / scale, o);
    SmallVector next;
    if (!Solve(x, ws, count, &next)) break;  // too many rejected samples: keep the last fit
    const double change = ((next - *beta).array().abs() / (1 + beta->array().abs())).maxCoeff();
    *beta = next;
    if (change <= o.tolerance) break;
  }
  return iteration;
}

}  // namespace

void RobustRegressionOptions::Check() const {
  if (!(tukey_c > 0) || !std::isfinite(tukey_c))
    throw core::InputError(core::Format("robust regression: tukey_c = %g, expected > 0", tukey_c));
  if (!(huber_k > 0) || !std::isfinite(huber_k))
    throw core::InputError(core::Format("robust regression: huber_k = %g, expected > 0", huber_k));
  if (max_iterations < 0)
    throw core::InputError(
        core::Format("robust regression: max_iterations = %d, expected >= 0", max_iterations));
  if (!(tolerance >= 0))
    throw core::InputError(
        core::Format("robust regression: tolerance = %g, expected >= 0", tolerance));
  if (min_samples < 0)
    throw core::InputError(
        core::Format("robust regression: min_samples = %d, expected >= 0", min_samples));
}

RobustRegressionResult FitRobustRegression(const Eigen::MatrixXd& x, const Eigen::MatrixXf& y,
                                           const Eigen::Matrix<std::uint8_t, -1, -1>& present,
                                           const RobustRegressionOptions& options) {
  options.Check();
  const Eigen::Index n = x.rows(), p = x.cols(), q = y.cols();
  if (p < 1 || p > kMaxCoefficients) {
    throw core::InputError(core::Format("robust regression: %ld coefficients, expected 1 to %d",
                                        static_cast<long>(p), kMaxCoefficients));
  }
  if (y.rows() != n) {
    throw core::InputError(
        core::Format("robust regression: %ld samples of responses for %ld rows "
                     "of the design",
                     static_cast<long>(y.rows()), static_cast<long>(n)));
  }
  if (present.size() != 0 && (present.rows() != n || present.cols() != q)) {
    throw core::InputError("robust regression: the presence mask does not match the responses");
  }
  if (!(x.col(0).array() == 1.0).all()) {
    throw core::InputError("robust regression: column 0 of the design must be the intercept (1)");
  }
  const Eigen::Index min_samples = std::max<Eigen::Index>(options.min_samples, p);
  RobustRegressionResult result;
  result.beta = Eigen::MatrixXd::Zero(p, q);
  result.iterations = Eigen::Matrix<std::int32_t, 1, -1>::Zero(q);
  result.samples = Eigen::Matrix<std::int32_t, 1, -1>::Zero(q);
  const Design design = x;
  Workspace ws;
  ws.rows.resize(n), ws.values.resize(n), ws.weights.resize(n), ws.scratch.resize(n),
      ws.sorted.resize(n);
  for (Eigen::Index j = 0; j < q; ++j) {
    std::size_t count = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (present.size() != 0 && !present(i, j)) continue;
      ws.rows[count] = static_cast<int>(i);
      ws.values[count] = y(i, j);
      ++count;
    }
    result.samples(j) = static_cast<std::int32_t>(count);
    if (count == 0) continue;
    SmallVector beta = SmallVector::Zero(p);
    if (static_cast<Eigen::Index>(count) < min_samples) {
      for (std::size_t k = 0; k < count; ++k) ws.scratch[k] = ws.values[k];
      beta(0) = Median(ws.scratch, count);
    } else {
      result.iterations(j) = FitOne(design, ws, count, options, &beta);
    }
    result.beta.col(j) = beta;
  }
  return result;
}

}  // namespace plavis::tracker
