#pragma once
// The four labial descriptors of the thesis's evaluation (section 4.2.1, fig. 4.2, 4.5, 4.8,
// 4.10), "calculés facilement à partir des trente points 3D qui contrôlent la géométrie des
// lèvres" after Abry, Boë et al., *Labialité et phonétique* (1980): the lip width A'
// ("la largeur"), the lip opening B' ("l'ouverture"), the lower-lip protrusion Pi and the
// upper-lip protrusion Ps. The thesis gives no formula; the project measures, on a posture in
// the skull frame (origin at the upper incisors, x left, y up, z out of the face):
//   A'  = ‖corner_left − corner_right‖₂: the distance between the two lip corners (the
//         commissures, group `lip_corners`);
//   B'  = y(upper inner midpoint) − y(lower inner midpoint): the vertical opening between the
//         inner lip contours on the midline (0 for a bilabial closure: thesis fig. 4.3 and
//         4.10, where [p b m] close the lips; docs/SPEAKER.md for its range);
//   Ps  = z of the upper lip's most anterior point, Pi = z of the lower lip's: their
//         protrusion in front of the upper incisors (a profile-view measure; the reference is
//         skull-fixed, so errors do not depend on it).
// The landmarks are chosen once, on the model's mean shape X0 (LipLandmarks), so every
// posture is measured on the same points.

#include <Eigen/Core>
#include <array>
#include <string>

#include "tracker/model/shape_model.h"

namespace plavis::tracker {

struct LipLandmarkOptions {
  /// Names of the inner-contour lip points start with this (the models of plavis: lip_inner_00
  /// … lip_inner_11, as FaceMeshOptions::inner_lip_prefix).
  std::string inner_prefix = "lip_inner_";
};

/// Indices of the landmark points in the model's point order, and their names.
struct LipLandmarks {
  int corner_right = -1, corner_left = -1;  ///< the `lip_corners` points, by x (x < x: right)
  int inner_upper = -1, inner_lower = -1;   ///< inner-contour points nearest the midline (|x|)
  int upper_front = -1, lower_front = -1;   ///< the lips' most anterior points (largest z)
  /// name of each of the six, in the order above
  std::array<std::string, 6> names;
};

/// Finds the landmarks on the model's mean shape: the two points of group `lip_corners`; among
/// the points of `upper_lip` that are not also `lower_lip` (the corners are both) whose name
/// starts with `inner_prefix`, the one with the smallest |x|, and likewise for the lower lip;
/// among all points of `upper_lip` (not `lower_lip`), the one with the largest z, and likewise.
/// Throws core::InputError naming the missing group or points.
LipLandmarks FindLipLandmarks(const ShapeModel& model, const LipLandmarkOptions& options = {});

/// A', B', Pi, Ps in mm.
struct LipDescriptors {
  double width = 0;                ///< A'
  double opening = 0;              ///< B'
  double lower_protrusion = 0;     ///< Pi
  double upper_protrusion = 0;     ///< Ps
  double operator[](int k) const;  ///< 0 A', 1 B', 2 Pi, 3 Ps
};
/// The JSON / figure keys of the four, in operator[]'s order: "A", "B", "Pi", "Ps".
inline constexpr std::array<const char*, 4> kLipDescriptorKeys = {"A", "B", "Pi", "Ps"};

/// The descriptors of one posture (3 × N points in the model's order, skull frame, mm).
LipDescriptors MeasureLips(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                           const LipLandmarks& landmarks);
/// The same for a 3N posture vector (x1 y1 z1 x2 ..., as ShapeModel::Synthesize).
LipDescriptors MeasurePostureLips(const Eigen::VectorXd& posture, const LipLandmarks& landmarks);

}  // namespace plavis::tracker
