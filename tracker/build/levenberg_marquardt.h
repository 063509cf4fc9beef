#pragma once
// A small dense Levenberg-Marquardt for the project's least-squares problems (calibration
// refinement, rigid head fit): Marquardt's scaling of the Jacobian's columns to unit norm, and
// each damped step solved by QR of [J; √λ I] δ = [−r; 0] rather than the normal equations.

#include <Eigen/Core>
#include <functional>

namespace plavis::tracker {

struct LevenbergMarquardtOptions {
  int max_iterations = 100;
  double relative_decrease = 1e-12;  ///< stop when the cost decreases by less than this fraction
};

struct LevenbergMarquardtResult {
  Eigen::VectorXd x;
  double cost = 0;  ///< ||r(x)||²
  int iterations = 0;
};

/// `linearise(x, r, J)` fills the residuals r (m) and, when J is not null, their Jacobian
/// (m × n) at x. Only decreasing steps are accepted, so the cost never increases.
LevenbergMarquardtResult LevenbergMarquardt(
    const std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j)>&
        linearise,
    Eigen::VectorXd x, const LevenbergMarquardtOptions& options = {});

}  // namespace plavis::tracker
