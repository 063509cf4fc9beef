#pragma once
// Measures of a confusion matrix (thesis eq. 5.1-5.8, section 5.3): identification and error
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

/// T = I / H(s) alone (eq. 5.8), exactly as ComputeMeasures(matrix).T (same arithmetic, same
/// reasons when null), without the other measures.
Measured RelativeTransmission(const ConfusionMatrix& matrix);

/// Similarity between stimuli (eq. 5.12): S_ij = Σ_k min(M_ik, M_jk) over responses k — the
/// thesis's ½ Σ (M_ki + M_kj - |M_ki - M_kj|) with its transposed layout.
Eigen::MatrixXd Similarity(const ConfusionMatrix& matrix);

/// Dissimilarity D = 1 - S / max S (eq. 5.13). Throws InputError if max S = 0.
Eigen::MatrixXd Dissimilarity(const Eigen::MatrixXd& similarity);

}  // namespace plavis::analysis

// The bootstrap intervals of these measures.
#include "analysis/bootstrap.h"  // IWYU pragma: export
