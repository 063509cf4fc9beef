#pragma once
// The pinhole camera of the thesis, section 1.3.2.1 (eq. 1.1-1.5), and rigid motions (1.8).
// Units: millimetres in 3D, pixels in images (u to the right, v down).

#include <Eigen/Core>
#include <optional>
#include <string>

namespace plavis::tracker {

using Matrix34 = Eigen::Matrix<double, 3, 4>;

/// Intrinsic parameters (eq. 1.1): focal lengths in pixels and principal point.
struct Intrinsics {
  double alpha_u = 1000, alpha_v = 1000;
  double u0 = 360, v0 = 288;
};

/// R = Rz(rz) · Ry(ry) · Rx(rx), angles in radians (eq. 1.2).
Eigen::Matrix3d EulerRotation(double rx, double ry, double rz);
/// The angles (rx, ry, rz) of a rotation built by EulerRotation (ry in [-π/2, π/2]).
Eigen::Vector3d EulerAngles(const Eigen::Matrix3d& rotation);

/// P = C [R | −R t] (eq. 1.3): a camera at position t (world frame) oriented by R
/// (world → camera).
Matrix34 ProjectionMatrix(const Intrinsics& c, const Eigen::Matrix3d& r, const Eigen::Vector3d& t);

/// (u, v) of a 3D point (eq. 1.5); nullopt if it projects at or behind the camera's plane
/// (P3·X ≤ 0 once P is scaled so that the camera looks along +P3).
std::optional<Eigen::Vector2d> Project(const Matrix34& p, const Eigen::Vector3d& point);

/// A calibrated view.
struct Camera {
  std::string name;
  Matrix34 P = Matrix34::Zero();
  int width = 720, height = 576;
};

/// A rigid motion X' = R(r) X + t (eq. 1.8), r the Euler angles of eq. 1.2 in radians.
struct RigidMotion {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Rotation() const { return EulerRotation(r.x(), r.y(), r.z()); }
  Eigen::Vector3d Apply(const Eigen::Vector3d& x) const { return Rotation() * x + t; }
  Eigen::Vector3d ApplyInverse(const Eigen::Vector3d& x) const {
    return Rotation().transpose() * (x - t);
  }
};

}  // namespace plavis::tracker
