#include "tracker/build/levenberg_marquardt.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace plavis::tracker {

LevenbergMarquardtResult LevenbergMarquardt(
    const std::function<void(const Eigen::VectorXd&, Eigen::VectorXd*, Eigen::MatrixXd*)>&
        linearise,
    Eigen::VectorXd x, const LevenbergMarquardtOptions& options) {
  constexpr double kMaxLambda = 1e16;
  const Eigen::Index n = x.size();
  Eigen::VectorXd r;
  Eigen::MatrixXd j;
  linearise(x, &r, nullptr);
  LevenbergMarquardtResult out;
  out.cost = r.squaredNorm();
  double lambda = 1e-3;
  while (out.iterations < options.max_iterations && out.cost > 0) {
    ++out.iterations;
    linearise(x, &r, &j);
    const Eigen::Index m = r.size();
    Eigen::VectorXd scale(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const double norm = j.col(k).norm();
      scale(k) = norm > 0 ? 1 / norm : 1;
    }
    Eigen::MatrixXd augmented(m + n, n);
    augmented.topRows(m) = j * scale.asDiagonal();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m + n);
    rhs.head(m) = -r;
    bool accepted = false;
    double new_cost = out.cost;
    Eigen::VectorXd trial_r;
    while (lambda < kMaxLambda) {
      augmented.bottomRows(n) = std::sqrt(lambda) * Eigen::MatrixXd::Identity(n, n);
      const Eigen::VectorXd candidate =
          x + scale.asDiagonal() * augmented.householderQr().solve(rhs);
      linearise(candidate, &trial_r, nullptr);
      new_cost = trial_r.squaredNorm();
      if (std::isfinite(new_cost) && new_cost < out.cost) {
        x = candidate;
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
        break;
      }
      lambda *= 10;
    }
    if (!accepted) break;
    const double decrease = out.cost - new_cost;
    out.cost = new_cost;
    if (decrease <= options.relative_decrease * (out.cost + decrease)) break;
  }
  out.x = std::move(x);
  return out;
}

}  // namespace plavis::tracker
