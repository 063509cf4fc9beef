#pragma once
// A small head motion during an utterance, as a speaker without a head rest has (docs/SPEAKER.md,
// "Head motion during utterances"): smooth, seeded, about the head's rest pose, so that the
// tracker's rigid pose has something to estimate. Each of the 6 pose coordinates (3 translations, 3
// Euler angles) is an independent stationary band-limited process: a sum of K cosines of random
// frequency (uniform in [min_hz, max_hz]) and random phase,
//
//   x(t) = σ √(2 / K) Σ_k cos(2π f_k t + φ_k),
//
// whose power spectrum is K lines in the band and whose variance, averaged over time, is σ²
// (each cosine contributes 1/2). It is defined in continuous time, so the motion of an instant
// does not depend on the frame rate. The rotation turns the head about a pivot in the upper
// neck (the atlanto-occipital joint), not about the skull frame's origin at the incisors.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/random.h"
#include "tracker/model/camera.h"

namespace plavis::speaker {

struct HeadMotionOptions {
  double translation_mm = 0;  ///< σ of each translation coordinate (0 = the head rest)
  double rotation_deg = 0;    ///< σ of each Euler angle (0 = the head rest)
  double min_hz = 0.1;        ///< the band of the motion (a slow sway ...
  double max_hz = 1.0;        ///< ... well below the articulation's 2-8 Hz)
  int components = 8;         ///< K cosines per coordinate
  /// The pivot of the rotations (mm, skull frame): 80 mm behind and 10 mm above the upper
  /// incisors, about where the skull rests on the atlas.
  Eigen::Vector3d pivot{0, 10, -80};
  std::uint64_t seed = core::kDefaultSeed;
  bool Active() const { return translation_mm > 0 || rotation_deg > 0; }
  void Check() const;  ///< throws InputError naming the option (--head-motion-mm, ...)
};

/// The head pose (X_world = R(r) X_skull + t) at each time of `times_s` (seconds on any
/// clock: the same time gives the same pose): R = R(r(t)), t = pivot − R pivot + d(t), with
/// r(t) and d(t) the processes above. All identity when the options are not Active().
std::vector<tracker::RigidMotion> HeadMotion(const HeadMotionOptions& options,
                                             const std::vector<double>& times_s);

}  // namespace plavis::speaker
