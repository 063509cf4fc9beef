#pragma once
// The rigid head motion of a posture (thesis section 1.4.2, eq. 1.8-1.9): the translation t and
// Euler angles r that best reproject the rigid points, known in the skull frame, onto their
// labels in every view.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tracker/model/camera.h"

namespace plavis::tracker {

/// A rigid point: its position in the skull frame and its labels in the views where it is seen.
struct RigidPointLabels {
  std::string name;
  Eigen::Vector3d in_skull;
  std::vector<std::pair<const Matrix34*, Eigen::Vector2d>> labels;
};

struct RigidFitResult {
  RigidMotion world_from_skull;  ///< X_world = R(r) X_skull + t
  double rms_px = 0;             ///< RMS reprojection distance over all labels
  int iterations = 0;
};

/// Minimises Σ ||x_i − proj(R X_i + t)||² (eq. 1.9) by Levenberg-Marquardt from `initial`
/// (or, when `initial` is null, from the Kabsch alignment of the triangulated rigid points).
/// Throws InputError (naming `posture`) with fewer than 3 rigid points seen in 2 views, or
/// fewer than 6 labels in all, or when those points are collinear, or for non-finite inputs or
/// a null P (naming the point).
RigidFitResult FitRigidMotion(const std::string& posture,
                              const std::vector<RigidPointLabels>& points,
                              const RigidMotion* initial = nullptr);

/// The rotation and translation that best map `from` onto `to` (columns are points) in the
/// least-squares sense (Kabsch/Umeyama without scale): to ≈ R from + t, R a proper rotation
/// (det +1). Throws InputError unless both have the same number of points, at least 3.
RigidMotion AlignPoints(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to);

}  // namespace plavis::tracker
