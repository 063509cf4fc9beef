#pragma once
// Measures of a confusion matrix (thesis eq. 5.1-5.8, SPEC.md 5): identification and error
// rates, entropies, transmitted information, van Son's error dispersion; with Miller-Madow
// bias correction and seeded bootstrap intervals.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/confusion.h"

namespace plavis::analysis {

/// A value that may be undefined for a given matrix; `reason` says why when it is (never a
/// silent 0 or NaN).
struct Measured {
  std::optional<double> value;
  std::string reason;  ///< empty when value is set

  static Measured Of(double v) { return {v, {}}; }
  static Measured Null(std::string why) { return {std::nullopt, std::move(why)}; }
  bool has_value() const { return value.has_value(); }
};

/// Measures of one matrix. Entropies and information in bits. p(s) is the row (stimulus)
/// frequency, p(r) the column (response) frequency, p(s,r) = M/N. A response counts as correct
/// when its label equals the stimulus label.
struct MatrixMeasures {
  double n = 0;                  ///< N = Σ M (eq. 5.1)
  Measured identification_rate;  ///< Σ_{s=r} p(s,r)
  Measured error_rate;           ///< ε = Σ_{s≠r} p(s,r) (eq. 5.4)
  Measured H_s;                  ///< H(s) = -Σ p(s) log2 p(s) (eq. 5.2)
  Measured H_r;                  ///< H(r) = -Σ p(r) log2 p(r)
  Measured H_M;                  ///< H(M) = -Σ p(s,r) log2 p(s,r) (eq. 5.3)
  Measured H_error;              ///< H_ε = -ε log2 ε - (1-ε) log2(1-ε) (eq. 5.5)
  Measured I;                    ///< I(s;r) = Σ p(s,r) log2(p(s,r)/(p(s)p(r))) (eq. 5.7)
  Measured T;                    ///< T = I / H(s) (eq. 5.8)
  Measured error_dispersion;     ///< d_s = 2^((H(M) - H(s) - H_ε)/ε) (eq. 5.6, van Son 1995)
  Measured I_miller_madow;       ///< I with the Miller-Madow correction of each entropy
  Measured T_miller_madow;       ///< I_miller_madow / H(s)
  std::vector<Measured> stimulus_rate;  ///< identification rate per stimulus row
};

/// Computes every measure of `matrix` (0 log 0 = 0). Undefined measures are null with a reason:
/// N = 0 ("no trials"), H(s) = 0 for T, ε = 0 for d_s, an empty stimulus row for its own rate.
MatrixMeasures ComputeMeasures(const ConfusionMatrix& matrix);

/// Similarity between stimuli (eq. 5.12): S_ij = Σ_k min(M_ik, M_jk) over responses k — the
/// thesis's ½ Σ (M_ki + M_kj - |M_ki - M_kj|) with its transposed layout.
Eigen::MatrixXd Similarity(const ConfusionMatrix& matrix);

/// Dissimilarity D = 1 - S / max S (eq. 5.13). Throws InputError if max S = 0.
Eigen::MatrixXd Dissimilarity(const Eigen::MatrixXd& similarity);

/// Seeded bootstrap of the identification rate and T.
struct BootstrapOptions {
  int replicates = 2000;          ///< number of resampled matrices
  double level = 0.95;            ///< two-sided coverage of the percentile interval
  std::uint64_t seed = 20050704;  ///< same seed → same interval
  /// Checks the options; returns false with a message naming the bad field.
  bool Check(std::string* error) const;
};

/// A percentile interval; null when undefined (e.g. N = 0).
struct Interval {
  std::optional<double> low, high;
};

struct BootstrapIntervals {
  Interval identification_rate;
  Interval T;
};

/// Percentile bootstrap: each replicate redraws every stimulus row as a multinomial with the
/// row's total and its observed response proportions (the number of presentations of each
/// stimulus is fixed by the design), then recomputes the measures. Draws use the project's
/// Rng (std::mt19937_64) with Boost.Random's binomial: the same seed gives the same interval.
BootstrapIntervals Bootstrap(const ConfusionMatrix& matrix, const BootstrapOptions& options);

}  // namespace plavis::analysis
