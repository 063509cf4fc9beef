#include "corpora/speaker/head_motion.h"

#include <array>
#include <cmath>

#include "core/error.h"
#include "core/random.h"

namespace plavis::speaker {

void HeadMotionOptions::Check() const {
  if (!(translation_mm >= 0 && translation_mm <= 20))
    throw core::InputError("--head-motion-mm: expected 0 to 20 mm, got " +
                           std::to_string(translation_mm));
  if (!(rotation_deg >= 0 && rotation_deg <= 10))
    throw core::InputError("--head-motion-deg: expected 0 to 10 degrees, got " +
                           std::to_string(rotation_deg));
  if (!(min_hz > 0 && max_hz >= min_hz && max_hz <= 10))
    throw core::InputError("head motion band: expected 0 < min_hz <= max_hz <= 10 Hz");
  if (components < 1 || components > 64)
    throw core::InputError("head motion: components expected 1 to 64");
  if (!pivot.allFinite()) throw core::InputError("head motion: the pivot is not finite");
}

std::vector<tracker::RigidMotion> HeadMotion(const HeadMotionOptions& options,
                                             const std::vector<double>& times_s) {
  options.Check();
  std::vector<tracker::RigidMotion> poses(times_s.size());
  if (!options.Active()) return poses;
  // 6 coordinates × K cosines: frequency and phase drawn in a fixed order.
  core::Rng rng(options.seed ^ 0x4EADB0B5ULL);
  const int k_count = options.components;
  std::array<std::vector<double>, 6> frequency, phase;
  for (int c = 0; c < 6; ++c) {
    for (int k = 0; k < k_count; ++k) {
      frequency[c].push_back(options.min_hz +
                             (options.max_hz - options.min_hz) * core::UniformUnit(rng));
      phase[c].push_back(2 * M_PI * core::UniformUnit(rng));
    }
  }
  const double gain = std::sqrt(2.0 / k_count);
  const double sigma[6] = {options.translation_mm,
                           options.translation_mm,
                           options.translation_mm,
                           options.rotation_deg * M_PI / 180,
                           options.rotation_deg * M_PI / 180,
                           options.rotation_deg * M_PI / 180};
  for (std::size_t i = 0; i < times_s.size(); ++i) {
    double x[6];
    for (int c = 0; c < 6; ++c) {
      double sum = 0;
      for (int k = 0; k < k_count; ++k)
        sum += std::cos(2 * M_PI * frequency[c][k] * times_s[i] + phase[c][k]);
      x[c] = sigma[c] * gain * sum;
    }
    tracker::RigidMotion& pose = poses[i];
    pose.r = Eigen::Vector3d(x[3], x[4], x[5]);
    pose.t = options.pivot - pose.Rotation() * options.pivot + Eigen::Vector3d(x[0], x[1], x[2]);
  }
  return poses;
}

}  // namespace plavis::speaker
