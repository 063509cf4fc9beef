#pragma once
// Camera calibration from a known 3D object (thesis section 1.3.2.2): the DLT of eq. 1.6 with
// P34 = 1, Hartley's normalised DLT, and a non-linear refinement of the reprojection error.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tracker/model/camera.h"

namespace plavis::tracker {

/// One labelled 2D-3D correspondence.
struct Correspondence {
  std::string point;      ///< bead name, for messages
  Eigen::Vector3d world;  ///< mm
  Eigen::Vector2d image;  ///< px
};

enum class DltMethod {
  kThesis,      ///< eq. 1.6: 11 unknowns, P34 = 1, linear least squares on raw coordinates
  kNormalised,  ///< Hartley: translate/scale image and world points, SVD of the 2n × 12 system
};

struct CalibrationOptions {
  DltMethod method = DltMethod::kNormalised;
  bool refine = true;  ///< Levenberg-Marquardt on the reprojection error after the DLT
  int max_iterations = 100;
  /// Smallest/largest singular value of the centred 3D points below which they are coplanar.
  double coplanarity_threshold = 1e-3;
  /// Throws core::InputError naming the field at fault and what is expected.
  void Check() const;
};

struct CalibrationResult {
  Matrix34 P;                       ///< scaled so that P34 = 1 (as the thesis)
  double rms_px = 0;                ///< RMS of the 2D reprojection distances
  std::vector<double> residual_px;  ///< per correspondence, same order as the input
  int iterations = 0;               ///< of the refinement (0 without)
};

/// Calibrates one camera. Throws InputError naming `camera` for invalid options, fewer than 6
/// correspondences, coplanar 3D points, non-finite coordinates (naming the point), or (kNormalised)
/// a world origin on the camera's focal plane, where P34 = 0 cannot be scaled to 1.
CalibrationResult Calibrate(const std::string& camera, const std::vector<Correspondence>& points,
                            const CalibrationOptions& options = {});

}  // namespace plavis::tracker
