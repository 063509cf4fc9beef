#pragma once
// Triangulation of a point seen in n ≥ 2 calibrated views (thesis eq. 1.7).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tracker/model/camera.h"

namespace plavis::tracker {

/// One observation of a point: the camera's projection matrix and the labelled position.
struct Observation {
  const Matrix34* P = nullptr;
  Eigen::Vector2d image;  ///< px
};

struct TriangulationResult {
  Eigen::Vector3d point;  ///< mm, world frame
  double rms_px = 0;      ///< RMS reprojection distance over the views
};

/// Linear least squares of eq. 1.7 (two rows per view), then, if `refine`, a few Gauss-Newton
/// steps on the reprojection error. Throws InputError naming `point` when it is seen in fewer
/// than 2 views, has non-finite coordinates, a view without (or with a non-finite) P, or when
/// the system of eq. 1.7 is rank deficient (parallel lines of sight, e.g. one camera twice).
TriangulationResult Triangulate(const std::string& point, const std::vector<Observation>& views,
                                bool refine = true);

}  // namespace plavis::tracker
