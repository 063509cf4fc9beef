#include "tracker/model/camera.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace plavis::tracker {

Eigen::Matrix3d EulerRotation(double rx, double ry, double rz) {
  // eq. 1.2: R = Rz Ry Rx.
  Eigen::Matrix3d x, y, z;
  x << 1, 0, 0, 0, std::cos(rx), -std::sin(rx), 0, std::sin(rx), std::cos(rx);
  y << std::cos(ry), 0, std::sin(ry), 0, 1, 0, -std::sin(ry), 0, std::cos(ry);
  z << std::cos(rz), -std::sin(rz), 0, std::sin(rz), std::cos(rz), 0, 0, 0, 1;
  return z * y * x;
}

Eigen::Vector3d EulerAngles(const Eigen::Matrix3d& r) {
  // From R = Rz Ry Rx: R(2,0) = -sin ry, R(2,1) = cos ry sin rx, R(2,2) = cos ry cos rx,
  // R(1,0) = sin rz cos ry, R(0,0) = cos rz cos ry.
  const double ry = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double rx = std::atan2(r(2, 1), r(2, 2));
  const double rz = std::atan2(r(1, 0), r(0, 0));
  return {rx, ry, rz};
}

Matrix34 ProjectionMatrix(const Intrinsics& c, const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Eigen::Matrix3d k;
  k << c.alpha_u, 0, c.u0, 0, c.alpha_v, c.v0, 0, 0, 1;  // eq. 1.1
  Matrix34 rt;
  rt.leftCols<3>() = r;
  rt.col(3) = -r * t;
  return k * rt;  // eq. 1.3
}

std::optional<Eigen::Vector2d> Project(const Matrix34& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d s = p.leftCols<3>() * x + p.col(3);  // eq. 1.4
  // The sign of P is arbitrary (a DLT with P34 = 1 may flip it): the point is in front when
  // its depth has the sign of the camera centre's side, i.e. det(P_3x3)·s_z > 0.
  const double depth = s.z() * (p.leftCols<3>().determinant() > 0 ? 1.0 : -1.0);
  if (!(depth > 0)) return std::nullopt;
  return Eigen::Vector2d(s.x() / s.z(), s.y() / s.z());  // eq. 1.5
}

}  // namespace plavis::tracker
