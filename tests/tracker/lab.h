#pragma once
// The lab of the tracker tests: four views of a head at the world origin (x to the face's left,
// y up, z out of the face, as the skull frame of the thesis, section 1.4.2), cameras 1 m away
// with a focal length of 1400 px and 720 × 576 images: two front views at ±15° and two profiles
// at ±90° about the vertical axis.

#include <Eigen/Geometry>
#include <cmath>

#include "tracker/model/camera.h"

namespace plavis::tracker::lab {

inline constexpr double kFocal = 1400, kDistance = 1000;

/// A camera at angle `degrees` about the world y axis (0 = in front of the face), looking at
/// the origin, image u to the right and v down: at 0°, R = diag(1, −1, −1) (camera x = world
/// x, camera y = −world y, camera z = −world z); the whole rig is turned by Ry(θ), so the
/// camera axes are Ry(θ) diag(1, −1, −1) and R (world → camera) is their transpose.
inline Matrix34 LabCamera(double degrees) {
  const double theta = degrees * M_PI / 180;
  Intrinsics c;
  c.alpha_u = c.alpha_v = kFocal;
  c.u0 = 360;
  c.v0 = 288;
  Eigen::Matrix3d ry;
  ry << std::cos(theta), 0, std::sin(theta), 0, 1, 0, -std::sin(theta), 0, std::cos(theta);
  const Eigen::Matrix3d axes = ry * Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Vector3d centre = kDistance * Eigen::Vector3d(std::sin(theta), 0, std::cos(theta));
  return ProjectionMatrix(c, axes.transpose(), centre);
}

/// Eq. 1.5 written out independently of tracker::Project (no visibility test).
inline Eigen::Vector2d Projected(const Matrix34& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d s = p * x.homogeneous();
  return s.head<2>() / s.z();
}

}  // namespace plavis::tracker::lab
