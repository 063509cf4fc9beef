// The frame costs as least-squares residual vectors (frame_cost.h: LocalAppearanceCost::
// Residuals), for the Levenberg-Marquardt optimiser. Kept apart from frame_cost.cc: the same
// prediction (eq. 3.5-3.7), its differences stored instead of summed.
#include <cmath>
#include <limits>

#include "core/error.h"
#include "tracker/track/frame_cost.h"

namespace plavis::tracker {

void LocalAppearanceCost::Residuals(const double* p, double* r) {
  if (planes_ == nullptr) throw core::Error("LocalAppearanceCost: no frame set");
  const int n = residual_size(), k = layout_.alpha_count;
  alpha_ = Eigen::Map<const Eigen::VectorXd>(p, k);
  Eigen::Map<Eigen::VectorXd>(points_.data(), points_.size()).noalias() = mean_ + modes_ * alpha_;
  if (!ProjectPoints(P_, layout_.Pose(p, fixed_pose_), points_, uv_.data())) {
    std::fill(r, r + n + k, std::numeric_limits<double>::infinity());
    return;
  }
  clamped_ =
      SampleDescriptors(*planes_, uv_.data(), static_cast<int>(points_.cols()), observed_.data());
  model_->Predict(alpha_, predicted_.data());
  double squared = 0;
  for (int i = 0; i < n; ++i) {
    const double e = static_cast<double>(observed_[i]) - predicted_[i];  // eq. 3.8
    r[i] = e / n;
    squared += e * e;
  }
  // The penalty folded in: Σ_j r_{n+j}² = K (2 D + K), so that ‖r‖² = (D + K)² = ε².
  const double d = std::sqrt(squared) / n;
  const double penalty = Penalty(alpha_.data(), k, penalty_);
  for (int j = 0; j < k; ++j)
    r[n + j] = std::sqrt(PenaltyTerm(alpha_[j], penalty_) * (2 * d + penalty));
  // The pose prior's factor on every entry: ‖r‖ = ε (1 + μ q) = ε'.
  const double factor = prior_.Factor(layout_.Pose(p, fixed_pose_));
  if (factor != 1)
    for (int i = 0; i < n + k; ++i) r[i] *= factor;
}

}  // namespace plavis::tracker
