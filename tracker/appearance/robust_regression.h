#pragma once
// Robust multilinear regression of appearance data on the articulatory parameters (thesis
// 2.2.2, footnote 16: "for each RGB component of each pixel an iterative method weights the
// estimation errors so as to give less influence to outliers"; 2.3.2 for the descriptors):
// iteratively reweighted least squares (IRLS). The thesis names no weight function; the
// project uses Tukey's biweight with c = 4.685 (95 % efficiency under Gaussian errors) on
// residuals scaled by their MAD, the usual default of robust regression (Huber is offered).

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace plavis::tracker {

struct RobustRegressionOptions {
  enum class Weight {
    kTukey,  ///< w(u) = (1 − u²)² for |u| < 1, else 0; u = r / (c s)
    kHuber,  ///< w(u) = min(1, 1 / |u|); u = r / (k s)
  };
  Weight weight = Weight::kTukey;
  double tukey_c = 4.685;
  double huber_k = 1.345;
  int max_iterations = 30;
  /// Stop when no coefficient moves by more than tolerance × (1 + its magnitude).
  double tolerance = 1e-5;
  /// A response with fewer present samples than this (and at least one) is fitted by its
  /// median with zero slopes; `min_samples` below the number of coefficients is raised to it.
  int min_samples = 0;
  /// Throws core::InputError naming the option at fault and what is expected.
  void Check() const;
};

/// Fits every column j of `y` (n samples × q responses) as y(:, j) ≈ X β_j by IRLS, where X
/// is n × p (the caller includes the intercept column). `present` (n × q, or empty = all
/// present) marks the samples to use: a texel missing from an image is left out of that
/// texel's fit. Returns β as p × q. The robust scale s is 1.4826 × the median absolute
/// residual of the present samples at each iteration; the start is the ordinary least-squares
/// fit. Throws InputError for mismatched sizes or bad options.
struct RobustRegressionResult {
  Eigen::MatrixXd beta;                           ///< p × q
  Eigen::Matrix<std::int32_t, 1, -1> iterations;  ///< per response
  Eigen::Matrix<std::int32_t, 1, -1> samples;     ///< present samples per response
};
RobustRegressionResult FitRobustRegression(const Eigen::MatrixXd& x, const Eigen::MatrixXf& y,
                                           const Eigen::Matrix<std::uint8_t, -1, -1>& present = {},
                                           const RobustRegressionOptions& options = {});

}  // namespace plavis::tracker
