#pragma once
// The measures of chapter 2's results: variance explained per articulatory parameter
// (table 2.2), eigen-visemes (PCA of the textures, table 2.1, fig. 2.3), residual RMS per
// viseme before and after modelling (fig. 2.6), and the automatic selection of the points of
// the local appearance model (section 2.3.2.1). Data are n samples (visemes) × q responses
// (texel channels or descriptor components) with a presence mask.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace plavis::tracker {

using PresenceMask = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>;

/// Variance of each response explained by each parameter ALONE (simple regression over the
/// present samples of that response): E(k, j) = cov(y_j, α_k)² / var(α_k), and the response's
/// variance V(j) (both with divisor n_j, the present samples). A response with fewer than 2
/// present samples has E = V = 0.
struct ExplainedVariance {
  Eigen::MatrixXd per_parameter;  ///< parameters × q
  Eigen::VectorXd total;          ///< q
};
ExplainedVariance ExplainedByEachParameter(const Eigen::MatrixXd& alpha, const Eigen::MatrixXf& y,
                                           const PresenceMask& present);

/// Table 2.2 over the responses with use[j] (empty = all): 100 Σ_j E(k, j) / Σ_j V(j) per
/// parameter and the cumulative 100 (1 − Σ SS_res / Σ SS_tot) of the fitted model
/// ŷ = β(0) + β(1..)ᵀ α (β: (1 + parameters) × q) over the same present samples. The
/// parameters may be correlated: the cumulative is not the sum (the thesis's caption).
struct VarianceTable {
  std::vector<double> per_parameter_percent;
  double cumulative_percent = 0;
};
VarianceTable VarianceExplained(const Eigen::MatrixXd& alpha, const Eigen::MatrixXf& y,
                                const PresenceMask& present, const Eigen::MatrixXd& beta,
                                const std::vector<std::uint8_t>& use = {});

/// Principal components of the samples over the responses present in every sample (and
/// use[j]): the share of the variance of each of the first `count` components (table 2.1) and
/// their unit directions in response space (q × count, 0 for responses left out).
struct EigenVisemes {
  std::vector<double> percent;
  std::vector<double> cumulative_percent;
  Eigen::MatrixXf directions;
  int responses = 0;  ///< used in the analysis
};
EigenVisemes PrincipalComponents(const Eigen::MatrixXf& y, const PresenceMask& present, int count,
                                 const std::vector<std::uint8_t>& use = {});

/// RMS per sample over its present responses (with use[j]) of y − reference, reference q
/// values per response (e.g. the training mean) or a full prediction (n × q).
std::vector<double> RmsPerSample(const Eigen::MatrixXf& y, const PresenceMask& present,
                                 const Eigen::MatrixXf& reference,
                                 const std::vector<std::uint8_t>& use = {});

/// Section 2.3.2.1: for each parameter, the points ranked by the sum over their `components`
/// responses (point p's responses are [components p, components (p + 1))) of the variance
/// that parameter explains (E above); the first `per_parameter` candidates are kept; the
/// union, in increasing point order, is returned, with each parameter's list (best first).
struct PointSelection {
  std::vector<int> points;
  std::vector<std::vector<int>> per_parameter;
  Eigen::MatrixXd scores;  ///< parameters × points
};
PointSelection SelectPoints(const ExplainedVariance& explained, int components,
                            const std::vector<std::uint8_t>& candidate, int per_parameter);

}  // namespace plavis::tracker
