#pragma once
// The virtual speaker's lips and jaw (internal to corpora/speaker).
//
// Lips: after the 3D lip model of Revéret & Benoît (1998, thesis section 1.4.1.2), each lip is
// a surface spanned by three polynomial contours across the mouth, parametrised by
// u ∈ [−1, 1] (right corner … left corner): the outer contour (vermilion border), the mid
// contour (the most protruding line of the red lip) and the inner contour (the free edge that
// bounds the mouth opening). Across a lip, from the outer (t = 0) to the inner contour (t = 1),
// the surface is the quadratic Bézier arc through the three (degree 2 across, degree 2-3
// along). The contours are computed by a small nonlinear physics: jaw rotation carrying the
// lower lip, spreading/rounding with arch sliding of the corners and protrusion, lip raising,
// volume conservation, and contact: the lips compress against each other instead of crossing.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "corpora/speaker/head_shape.h"

namespace plavis::speaker::detail {

/// The jaw: a rigid rotation about the condylar axis (parallel to x, behind and above the jaw
/// angle) plus a protrusion along the articular eminence. Soft tissue follows with a weight w:
/// rotated by w·angle and translated by w·protrusion.
struct Jaw {
  static constexpr double kPivotY = 20, kPivotZ = -85;
  static constexpr double kGlidePerDeg2 = 0.016;  ///< condylar glide, mm per degree²
  double angle_rad = 0;
  double protrusion_mm = 0;
  Eigen::Vector3d Move(const Eigen::Vector3d& p, double w) const;
};

/// Articulatory drive of the lips for one posture (the world's controls plus token deviations).
struct LipDrive {
  Jaw jaw;
  double rounding = 0, extra_protrusion = 0, lower_raise = 0, upper_raise = 0, smile = 0;
  double d_width = 0, d_protrusion = 0, d_lower = 0, d_upper = 0;
  std::array<double, 2> d_corner_y = {0, 0};  ///< right (u < 0), left (u > 0)
};

/// The six contours at one u.
struct LipSection {
  Eigen::Vector3d outer[2], mid[2], inner[2];  ///< [0] upper lip, [1] lower lip
  bool contact = false;
  /// Point of lip `lip` at t ∈ [0, 1] (0 outer, 0.5 ≈ mid, 1 inner): quadratic Bézier.
  Eigen::Vector3d At(int lip, double t) const;
};

class LipModel {
 public:
  static constexpr double kHalfWidth = Landmarks::kMouthHalfWidth;
  static constexpr double kInnerCorner = 0.93;  ///< |u| beyond which the inner lens is shut

  explicit LipModel(const HeadShape& head);

  /// The contours at u for a drive (a default drive gives the rest geometry).
  LipSection Section(const LipDrive& drive, double u) const;
  /// Rest geometry at u.
  LipSection Rest(double u) const { return Section(LipDrive{}, u); }

  /// Vermilion height of the upper/lower lip at rest, mm, at u.
  static double UpperHeight(double u);
  static double LowerHeight(double u);

 private:
  struct Table {
    std::vector<Eigen::Vector3d> v;
    Eigen::Vector3d operator()(double u) const;
  };
  Table outer_u0_, outer_l0_, inner0_;
};

}  // namespace plavis::speaker::detail
