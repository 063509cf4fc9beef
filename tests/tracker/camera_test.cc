#include "tracker/model/camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace plavis::tracker {
namespace {

// Angles of order 0.1 rad back from a rotation matrix, and projections of a few hundred px through
// an exact P: double rounding only.
constexpr double kAngleRounding_rad = 1e-14;
constexpr double kProjectionRounding_px = 1e-12;

// eq. 1.2 by hand: a rotation of 90° about z maps x to y; Rz Ry Rx order: rotating by rx
// first, then ry, then rz.
TEST(EulerRotation, AxesByHand) {
  const Eigen::Matrix3d rz = EulerRotation(0, 0, M_PI / 2);
  EXPECT_TRUE((rz * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
  const Eigen::Matrix3d rx = EulerRotation(M_PI / 2, 0, 0);
  EXPECT_TRUE((rx * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  // Rx(90°) then Rz(90°): y → z (by Rx) → z (Rz leaves z).
  const Eigen::Matrix3d both = EulerRotation(M_PI / 2, 0, M_PI / 2);
  EXPECT_TRUE((both * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  const Eigen::Vector3d angles = EulerAngles(EulerRotation(0.1, -0.2, 0.3));
  EXPECT_NEAR(angles.x(), 0.1, kAngleRounding_rad);
  EXPECT_NEAR(angles.y(), -0.2, kAngleRounding_rad);
  EXPECT_NEAR(angles.z(), 0.3, kAngleRounding_rad);
}

// A camera at (0, 0, 1000) looking down −z (R = diag(1, −1, −1) keeps x, flips y and z so
// that image v grows downwards): a point at the origin projects on the principal point, and a
// point at x = 10 mm projects 10 · 1000 / 1000 = 10 px to the right.
TEST(Project, PinholeByHand) {
  Intrinsics c;
  c.alpha_u = c.alpha_v = 1000;
  c.u0 = 360;
  c.v0 = 288;
  Eigen::Matrix3d r = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Matrix34 p = ProjectionMatrix(c, r, Eigen::Vector3d(0, 0, 1000));
  const auto centre = Project(p, Eigen::Vector3d::Zero());
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x(), 360, kProjectionRounding_px);
  EXPECT_NEAR(centre->y(), 288, kProjectionRounding_px);
  const auto right = Project(p, Eigen::Vector3d(10, 5, 0));
  EXPECT_NEAR(right->x(), 370, kProjectionRounding_px);
  EXPECT_NEAR(right->y(), 283, kProjectionRounding_px);  // y up in the world → v smaller
  // Behind the camera: no projection, whatever the sign of P.
  EXPECT_FALSE(Project(p, Eigen::Vector3d(0, 0, 2000)).has_value());
  EXPECT_FALSE(Project(-p, Eigen::Vector3d(0, 0, 2000)).has_value());
  EXPECT_TRUE(Project(-p, Eigen::Vector3d::Zero()).has_value());
}

}  // namespace
}  // namespace plavis::tracker
