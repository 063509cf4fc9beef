#pragma once
// The 3D error of a tracked posture against the ground truth (thesis section 4.2: "l'erreur
// résiduelle 3D RMS, calculée avec tous les points du modèle géométrique"), in the skull frame:
// the postures X = X0 + M_X α (eq. 1.11) of the two parameter vectors, head motion excluded as
// in the thesis ("les mouvements de tête n'ont pas été considérés", 4.2.2.2). The head pose is
// evaluated apart (PoseError).

#include <Eigen/Core>

#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

/// sqrt((1/N) Σ_i ‖X_i(a) − X_i(b)‖²) over the model's N points, in mm: ‖M_X (a − b)‖₂ / √N.
/// Throws core::InputError when a or b does not have one value per parameter.
double PostureRms(const ShapeModel& model, const Eigen::VectorXd& a, const Eigen::VectorXd& b);

/// The RMS over N points of two 3N posture vectors (x1 y1 z1 x2 ...), mm.
double PostureRms(const Eigen::VectorXd& posture_a, const Eigen::VectorXd& posture_b);

/// Error of a head pose: ‖t − t_truth‖₂ (mm) and the angle of the rotation R_truthᵀ R (degrees).
struct PoseError {
  double translation_mm = 0;
  double rotation_deg = 0;
};
PoseError ComparePoses(const RigidMotion& pose, const RigidMotion& truth);

/// The RMS over the model's points of the two postures placed by their head poses in the world
/// frame (X_world = R(r) X + t): the error including head motion, mm.
double WorldRms(const ShapeModel& model, const Eigen::VectorXd& alpha, const RigidMotion& pose,
                const Eigen::VectorXd& truth_alpha, const RigidMotion& truth_pose);

}  // namespace plavis::tracker
