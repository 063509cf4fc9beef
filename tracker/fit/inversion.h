#pragma once
// Inverting the shape model on 3D points (thesis section 4.1.2.1, the "ground truth" of the
// tracker's evaluation): the articulatory parameters α and the head pose (t, r) whose model
// posture best matches measured 3D points, by non-linear least squares
//
//   min over α, t, r of  Σ_i ||R(r) (X0_i + M_i α) + t − Y_i||²  +  prior · ||α||²
//
// (eq. 1.11 for X0 + M α, eq. 1.8 and 1.2 for the rigid motion), over the points i that are
// present, solved with the shared Levenberg-Marquardt of tracker/build.

#include <Eigen/Core>
#include <string>

#include "tracker/build/levenberg_marquardt.h"
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

struct InversionOptions {
  /// Estimate the head pose with α. When false the pose stays at the start's pose (identity
  /// without a start): the observed points are then taken to be in the skull frame.
  bool estimate_pose = true;
  /// Weight (mm² per σ²) of a weak ridge prior on α. It keeps α defined when the present
  /// points do not constrain every parameter (e.g. no throat point: lar1) and costs almost
  /// nothing otherwise: a parameter that moves the points by s mm per σ in all
  /// (s² = ||M_k||²) is pulled towards 0 by about the fraction prior / s²: from 6e-7 (jaw1,
  /// s² = 1562 mm²) to 1.3e-5 (lips4, 75 mm²) for the virtual speaker's model.
  double prior = 1e-3;
  LevenbergMarquardtOptions lm;
  /// Throws core::InputError naming the parameter at fault and what is expected.
  void Check() const;
};

/// The parameters found for one set of observed points.
struct Inversion {
  Eigen::VectorXd alpha;  ///< one per model parameter, in σ
  RigidMotion pose;       ///< observed ≈ R(r) X_skull + t
  double rms_mm = 0;      ///< sqrt(mean over present points of ||residual||²), prior excluded
  int evaluations = 0;    ///< evaluations of the residuals (with or without the Jacobian)
  int points = 0;         ///< points present (columns without NaN)
};

/// Inverts the model on `observed` (3 × point_count, one column per model point in the
/// model's order; a column with a NaN coordinate is a missing point). `start` (may be null)
/// is the warm start, e.g. the previous frame; without it α starts at 0 and the pose at the
/// rigid alignment (Kabsch) of X0 on the present points. Throws InputError for a wrong number
/// of columns, an infinite coordinate, too few present points (3 with the pose, 1 without),
/// a start with the wrong number of parameters, or bad options.
Inversion InvertShapeModel(const ShapeModel& model, const Eigen::Matrix3Xd& observed,
                           const Inversion* start, const InversionOptions& options = {});

/// The model points after a pose and parameters: R(r) (X0 + M α) + t, 3 × point_count.
Eigen::Matrix3Xd PosedPoints(const ShapeModel& model, const Eigen::VectorXd& alpha,
                             const RigidMotion& pose);

/// RMS distance (mm) between the posed model points and the present observed points (NaN
/// when none is present). Throws InputError for a wrong number of columns.
double RmsResidual(const ShapeModel& model, const Eigen::VectorXd& alpha, const RigidMotion& pose,
                   const Eigen::Matrix3Xd& observed);

}  // namespace plavis::tracker
