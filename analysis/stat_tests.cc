#include "analysis/stat_tests.h"

#include <Eigen/Core>
#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "analysis/number_text.h"
#include "core/error.h"

namespace plavis::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Upper tail of F(d1, d2) at f; f = +inf gives 0.
double FUpperTail(double f, double d1, double d2) {
  if (std::isnan(f)) return kNaN;
  if (f == kInf) return 0;
  if (f <= 0) return 1;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f(d1, d2), f));
}

/// Orthonormal Helmert contrasts of k levels: k × (k-1), column j compares level j+1 with the
/// mean of levels 0..j (R's contr.helmert with unit-length columns). Columns are orthonormal
/// and orthogonal to the unit vector.
Eigen::MatrixXd HelmertContrasts(int k) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(k, k - 1);
  for (int j = 0; j < k - 1; ++j) {
    const double m = j + 1;  // number of levels before level j+1
    const double norm = std::sqrt(m + m * m);
    for (int i = 0; i <= j; ++i) c(i, j) = -1 / norm;
    c(j + 1, j) = m / norm;
  }
  return c;
}

/// Kronecker product a ⊗ b: row i·rows(b) + r, column j·cols(b) + s holds a(i,j)·b(r,s), which
/// matches cells in row-major order of two factors (the second varies fastest).
Eigen::MatrixXd Kronecker(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd k(a.rows() * b.rows(), a.cols() * b.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      k.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
    }
  }
  return k;
}

/// "A=a2, B=b1" — the levels of cell `cell` (row-major, last factor fastest).
std::string CellName(const WithinSubjectData& data, std::size_t cell) {
  std::vector<std::size_t> index(data.levels.size());
  for (std::size_t f = data.levels.size(); f-- > 0;) {
    index[f] = cell % data.levels[f].size();
    cell /= data.levels[f].size();
  }
  std::string name;
  for (std::size_t f = 0; f < index.size(); ++f) {
    if (f > 0) name += ", ";
    name += data.factor_names[f] + "=" + data.levels[f][index[f]];
  }
  return name;
}

/// One effect tested against its subject × effect error term. `y` holds the subject-centred
/// data (n × cells), `contrasts` the orthonormal contrasts of the effect (cells × df), `zero`
/// the sum of squares below which an SS is rounding noise.
AnovaEffect TestEffect(std::string name, const Eigen::MatrixXd& y, const Eigen::MatrixXd& contrasts,
                       double zero) {
  const Eigen::Index n = y.rows();
  const Eigen::MatrixXd scores = y * contrasts;  // n × df
  const Eigen::RowVectorXd mean = scores.colwise().mean();
  const Eigen::MatrixXd centred = scores.rowwise() - mean;

  AnovaEffect e;
  e.name = std::move(name);
  const double df = static_cast<double>(contrasts.cols());
  e.df_effect = df;
  e.df_error = df * static_cast<double>(n - 1);
  e.ss_effect = static_cast<double>(n) * mean.squaredNorm();
  e.ss_error = centred.squaredNorm();
  e.partial_eta2 = e.ss_effect / (e.ss_effect + e.ss_error);

  const bool no_error = e.ss_error <= zero;
  if (no_error) {
    // Every subject shows the same contrast scores: F is infinite if there is an effect at
    // all, undefined otherwise; ε (0/0) is undefined.
    const bool no_effect = e.ss_effect <= zero;
    e.F = no_effect ? kNaN : kInf;
    e.p = no_effect ? kNaN : 0;
    e.partial_eta2 = no_effect ? kNaN : 1;
    e.gg_epsilon = contrasts.cols() == 1 ? 1 : kNaN;
    e.p_gg = e.p;
    return e;
  }
  e.F = (e.ss_effect / e.df_effect) / (e.ss_error / e.df_error);
  e.p = FUpperTail(e.F, e.df_effect, e.df_error);

  if (contrasts.cols() == 1) {
    e.gg_epsilon = 1;  // exactly, without rounding
  } else {
    // S: sample covariance of the contrast scores; ε = tr(S)² / (df · tr(S²)), S symmetric.
    const Eigen::MatrixXd s = centred.transpose() * centred / static_cast<double>(n - 1);
    const double trace = s.trace();
    e.gg_epsilon = trace * trace / (df * s.squaredNorm());
  }
  e.p_gg = FUpperTail(e.F, e.df_effect * e.gg_epsilon, e.df_error * e.gg_epsilon);
  return e;
}

}  // namespace

McNemarResult McNemar(double a, double b) {
  for (const auto& [label, value] : {std::pair{"a", a}, std::pair{"b", b}}) {
    if (!std::isfinite(value) || value < 0 || value != std::floor(value)) {
      throw core::InputError(std::string("McNemar: count ") + label + " = " + RoundTripText(value) +
                             ", expected a non-negative whole number");
    }
  }
  McNemarResult r;
  r.a = a;
  r.b = b;
  const double n = a + b;
  if (n == 0) return r;  // no discordant pair: χ² undefined, exact p = 1

  const boost::math::chi_squared chi2_1(1);
  const double d = std::abs(a - b);
  r.chi2 = d * d / n;
  r.p = boost::math::cdf(boost::math::complement(chi2_1, *r.chi2));
  // Edwards' correction, never below 0 (as R's mcnemar.test, which applies none when a = b).
  const double dc = std::max(0.0, d - 1);
  r.chi2_corrected = dc * dc / n;
  r.p_corrected = boost::math::cdf(boost::math::complement(chi2_1, *r.chi2_corrected));
  // Exact: the binomial with p = 1/2 is symmetric, so the two-sided p (R's binom.test) is twice
  // the smaller tail.
  const boost::math::binomial bin(n, 0.5);
  r.p_exact = std::min(1.0, 2 * boost::math::cdf(bin, std::min(a, b)));
  return r;
}

McNemarResult McNemarPaired(const std::vector<bool>& x, const std::vector<bool>& y) {
  if (x.size() != y.size()) {
    throw core::InputError("McNemarPaired: x has " + std::to_string(x.size()) +
                           " outcomes, y has " + std::to_string(y.size()) +
                           "; expected one pair per participant or item");
  }
  double a = 0, b = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] && !y[i]) ++a;
    if (!x[i] && y[i]) ++b;
  }
  return McNemar(a, b);
}

RepeatedMeasuresAnova RmAnova(const WithinSubjectData& data) {
  const std::size_t factors = data.factor_names.size();
  if (factors != 1 && factors != 2) {
    throw core::InputError("RmAnova: " + std::to_string(factors) + " factors, expected 1 or 2");
  }
  if (data.levels.size() != factors) {
    throw core::InputError("RmAnova: " + std::to_string(factors) + " factor names but " +
                           std::to_string(data.levels.size()) + " lists of levels");
  }
  std::size_t cells = 1;
  for (std::size_t f = 0; f < factors; ++f) {
    if (data.levels[f].size() < 2) {
      throw core::InputError("RmAnova: factor '" + data.factor_names[f] + "' has " +
                             std::to_string(data.levels[f].size()) +
                             " level(s), expected at least 2");
    }
    cells *= data.levels[f].size();
  }
  const std::size_t n = data.values.size();
  if (n < 2) {
    throw core::InputError("RmAnova: " + std::to_string(n) + " subject(s), expected at least 2");
  }
  Eigen::MatrixXd y(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(cells));
  for (std::size_t s = 0; s < n; ++s) {
    const auto& row = data.values[s];
    if (row.size() != cells) {
      throw core::InputError("RmAnova: subject " + std::to_string(s + 1) + " has " +
                             std::to_string(row.size()) + " cells, expected " +
                             std::to_string(cells));
    }
    for (std::size_t c = 0; c < cells; ++c) {
      if (!std::isfinite(row[c])) {
        throw core::InputError("RmAnova: subject " + std::to_string(s + 1) + ", cell " +
                               std::to_string(c + 1) + " (" + CellName(data, c) + ") is " +
                               RoundTripText(row[c]) + ", expected a finite value");
      }
      y(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(c)) = row[c];
    }
  }

  // Removing each subject's mean changes no contrast score (contrasts sum to 0) but keeps
  // constant rows exactly 0. SS below `zero` (relative 1e-12 on the scale of the values) are
  // rounding noise.
  const double zero = 1e-24 * y.squaredNorm();
  y = y.colwise() - y.rowwise().mean();

  RepeatedMeasuresAnova result;
  result.subjects = static_cast<int>(n);
  const int k0 = static_cast<int>(data.levels[0].size());
  if (factors == 1) {
    result.effects.push_back(TestEffect(data.factor_names[0], y, HelmertContrasts(k0), zero));
    return result;
  }
  const int k1 = static_cast<int>(data.levels[1].size());
  const Eigen::MatrixXd h0 = HelmertContrasts(k0), h1 = HelmertContrasts(k1);
  const Eigen::MatrixXd mean0 = Eigen::MatrixXd::Constant(k0, 1, 1 / std::sqrt(double(k0)));
  const Eigen::MatrixXd mean1 = Eigen::MatrixXd::Constant(k1, 1, 1 / std::sqrt(double(k1)));
  result.effects.push_back(TestEffect(data.factor_names[0], y, Kronecker(h0, mean1), zero));
  result.effects.push_back(TestEffect(data.factor_names[1], y, Kronecker(mean0, h1), zero));
  result.effects.push_back(
      TestEffect(data.factor_names[0] + ":" + data.factor_names[1], y, Kronecker(h0, h1), zero));
  return result;
}

PairedTResult PairedTTest(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) {
    throw core::InputError("PairedTTest: x has " + std::to_string(x.size()) + " values, y has " +
                           std::to_string(y.size()) + "; expected one pair per participant");
  }
  const std::size_t n = x.size();
  if (n < 2) {
    throw core::InputError("PairedTTest: " + std::to_string(n) + " pair(s), expected at least 2");
  }
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      throw core::InputError("PairedTTest: pair " + std::to_string(i + 1) + " is (" +
                             RoundTripText(x[i]) + ", " + RoundTripText(y[i]) +
                             "), expected finite values");
    }
    d[i] = x[i] - y[i];
  }
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(n);
  double ss = 0;
  for (double v : d) ss += (v - mean) * (v - mean);
  PairedTResult r;
  r.mean_difference = mean;
  r.df = static_cast<double>(n - 1);
  const double se = std::sqrt(ss / r.df / static_cast<double>(n));
  // Same rule as R's t.test ("data are essentially constant"), also for all-zero differences.
  if (se <= 10 * std::numeric_limits<double>::epsilon() * std::abs(mean)) {
    throw core::InputError("PairedTTest: the differences are constant (all " + RoundTripText(mean) +
                           "), t is undefined");
  }
  r.t = mean / se;
  const boost::math::students_t dist(r.df);
  r.p = 2 * boost::math::cdf(boost::math::complement(dist, std::abs(r.t)));
  const double q = boost::math::quantile(boost::math::complement(dist, 0.025));
  r.ci_low = mean - q * se;
  r.ci_high = mean + q * se;
  return r;
}

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  const std::size_t m = p.size();
  for (std::size_t i = 0; i < m; ++i) {
    if (!(p[i] >= 0 && p[i] <= 1)) {
      throw core::InputError("HolmAdjust: p-value " + std::to_string(i + 1) + " is " +
                             RoundTripText(p[i]) + ", expected a probability in [0, 1]");
    }
  }
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&p](std::size_t i, std::size_t j) { return p[i] < p[j]; });
  std::vector<double> adjusted(m);
  double running = 0;  // cumulative maximum of (m - rank) · p over the sorted p
  for (std::size_t rank = 0; rank < m; ++rank) {
    const std::size_t i = order[rank];
    running = std::max(running, static_cast<double>(m - rank) * p[i]);
    adjusted[i] = std::min(1.0, running);
  }
  return adjusted;
}

double ChiSquaredUpperTail(double x, double df) {
  if (!(df > 0) || !std::isfinite(df)) {
    throw core::InputError("ChiSquaredUpperTail: df = " + RoundTripText(df) +
                           ", expected a positive finite number");
  }
  if (std::isnan(x)) throw core::InputError("ChiSquaredUpperTail: x is nan");
  if (x <= 0) return 1;
  if (x == kInf) return 0;
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(df), x));
}

}  // namespace plavis::analysis
