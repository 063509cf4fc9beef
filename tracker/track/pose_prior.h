#pragma once
// A temporal prior on the head pose (not in the thesis: docs/TRACKING.md, "The pose prior").
//
// From one camera the head's distance and its tilt are loosely determined: moving the face a
// centimetre along the line of sight, or tilting it a few degrees while the articulation
// compensates, changes the cost ε(p) of eq. 3.9 very little, and the thesis's tracker, which
// searches the 13 parameters afresh on every frame, lets the pose wander along that valley (on
// the virtual speaker, whose head is still, the distance drifts by 5-15 mm over a sentence and
// the articulatory estimate with it). The prior makes a pose away from the recent poses cost
// more, relatively to the frame's own cost, so that it only decides along the directions the
// image leaves free:
//   ε'(p) = ε(p) (1 + μ q),  q = Σ_xyz ((t − t̄) / s_t)² + Σ_xyz ((r − r̄) / s_r)²,
// with (t̄, r̄) the reference pose: the previous frames' estimates averaged with the time
// constant τ (t̄_k = a t̄_{k−1} + (1 − a) t_{k−1}, a = exp(−1 / (τ fps)); τ = 0: the previous
// frame's pose). Being a factor, μ means the same for every appearance model, whose ε differ
// by orders of magnitude. μ = 0 turns it off (the thesis's cost).

#include <string>

#include "tracker/model/camera.h"

namespace plavis::tracker {

struct PosePriorOptions {
  /// μ: a pose one scale away from the reference in one coordinate raises ε by this fraction.
  double weight = 0;
  double scale_mm = 1;         ///< s_t, on each translation
  double scale_deg = 1;        ///< s_r, on each rotation angle
  double time_constant_s = 1;  ///< τ of the reference pose; 0: the previous frame's pose
  bool enabled() const { return weight > 0; }
  /// Throws core::InputError naming the option at fault ('--pose-prior', '--pose-prior-mm',
  /// '--pose-prior-deg', '--pose-prior-tau') and what is expected: each finite, the scales
  /// > 0, μ and τ ≥ 0.
  void Check() const;
};

/// 1 + μ q of the pose (t, r in radians) against the reference (see above).
double PosePriorFactor(const RigidMotion& pose, const RigidMotion& reference,
                       const PosePriorOptions& options);

/// The reference pose (t̄, r̄) along a track: starts at the first frame's estimate, then moves
/// towards each new estimate with the time constant τ.
class PoseReference {
 public:
  PoseReference(const PosePriorOptions& options, double fps);
  /// Adds the estimate of the frame just tracked.
  void Add(const RigidMotion& estimate);
  bool empty() const { return empty_; }
  const RigidMotion& pose() const { return reference_; }

 private:
  double keep_ = 0;  // a = exp(−1 / (τ fps))
  bool empty_ = true;
  RigidMotion reference_;
};

/// The prior a frame cost applies: none, or the options and the reference pose of the frame.
class ActivePosePrior {
 public:
  void Set(const PosePriorOptions& options, const RigidMotion& reference, bool pose_estimated) {
    active_ = pose_estimated && options.enabled();
    options_ = options;
    reference_ = reference;
  }
  void Clear() { active_ = false; }
  /// The factor of `pose` (1 when inactive).
  double Factor(const RigidMotion& pose) const {
    return active_ ? PosePriorFactor(pose, reference_, options_) : 1.0;
  }

 private:
  bool active_ = false;
  PosePriorOptions options_;
  RigidMotion reference_;
};

}  // namespace plavis::tracker
