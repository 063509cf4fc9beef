#include "tracker/track/penalty.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

void PenaltyOptions::Check() const {
  if (!std::isfinite(lambda) || lambda < 0) {
    throw core::InputError(
        core::Format("penalty option 'lambda': expected a finite λ ≥ 0, got %g", lambda));
  }
  if (!std::isfinite(gamma) || gamma < 0) {
    throw core::InputError(
        core::Format("penalty option 'gamma': expected a finite γ ≥ 0, got %g", gamma));
  }
}

double PenaltyTerm(double x, const PenaltyOptions& options) {
  const double excess = std::abs(x) - options.gamma;
  if (!(excess >= 0)) return std::isnan(x) ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  return options.lambda * std::expm1(excess * excess);  // λ (e^{(|x|−γ)²} − 1), eq. 3.10
}

double Penalty(const double* alpha, int count, const PenaltyOptions& options) {
  double k = 0;
  for (int i = 0; i < count; ++i) k += PenaltyTerm(alpha[i], options);
  return k;
}

double Penalty(const Eigen::Ref<const Eigen::VectorXd>& alpha, const PenaltyOptions& options) {
  return Penalty(alpha.data(), static_cast<int>(alpha.size()), options);
}

double TrackingCost(double squared_norm, std::int64_t count, const double* alpha, int alpha_count,
                    const PenaltyOptions& options) {
  if (count <= 0) return std::numeric_limits<double>::infinity();
  return std::sqrt(squared_norm) / static_cast<double>(count) +
         Penalty(alpha, alpha_count, options);
}

double TrackingCost(const Eigen::Ref<const Eigen::VectorXd>& residual,
                    const Eigen::Ref<const Eigen::VectorXd>& alpha, const PenaltyOptions& options) {
  return TrackingCost(residual.squaredNorm(), residual.size(), alpha.data(),
                      static_cast<int>(alpha.size()), options);
}

}  // namespace plavis::tracker
