#include "tracker/track/pose_prior.h"

#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

void PosePriorOptions::Check() const {
  const auto bad = [](const char* option, const char* expected, double value) {
    return core::Format("%s: expected %s, got %g", option, expected, value);
  };
  if (!(std::isfinite(weight) && weight >= 0))
    throw core::InputError(bad("--pose-prior", "a finite μ ≥ 0", weight));
  if (!(std::isfinite(scale_mm) && scale_mm > 0))
    throw core::InputError(bad("--pose-prior-mm", "a finite scale > 0 mm", scale_mm));
  if (!(std::isfinite(scale_deg) && scale_deg > 0))
    throw core::InputError(bad("--pose-prior-deg", "a finite scale > 0°", scale_deg));
  if (!(std::isfinite(time_constant_s) && time_constant_s >= 0))
    throw core::InputError(
        bad("--pose-prior-tau", "a finite time constant ≥ 0 s", time_constant_s));
}

double PosePriorFactor(const RigidMotion& pose, const RigidMotion& reference,
                       const PosePriorOptions& options) {
  const double scale_rad = options.scale_deg * M_PI / 180;
  const double q = ((pose.t - reference.t) / options.scale_mm).squaredNorm() +
                   ((pose.r - reference.r) / scale_rad).squaredNorm();
  return 1 + options.weight * q;
}

PoseReference::PoseReference(const PosePriorOptions& options, double fps)
    : keep_(options.time_constant_s > 0 ? std::exp(-1 / (options.time_constant_s * fps)) : 0) {}

void PoseReference::Add(const RigidMotion& estimate) {
  if (empty_) {
    reference_ = estimate;
    empty_ = false;
    return;
  }
  reference_.t = keep_ * reference_.t + (1 - keep_) * estimate.t;
  reference_.r = keep_ * reference_.r + (1 - keep_) * estimate.r;
}

}  // namespace plavis::tracker
