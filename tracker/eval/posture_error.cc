#include "tracker/eval/posture_error.h"

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

double PostureRms(const ShapeModel& model, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size() || a.size() != model.modes().cols()) {
    throw core::InputError(core::Format("PostureRms: %d and %d parameters for a model of %d",
                                        static_cast<int>(a.size()), static_cast<int>(b.size()),
                                        static_cast<int>(model.modes().cols())));
  }
  return (model.modes() * (a - b)).norm() / std::sqrt(static_cast<double>(model.point_count()));
}

double PostureRms(const Eigen::VectorXd& posture_a, const Eigen::VectorXd& posture_b) {
  return (posture_a - posture_b).norm() / std::sqrt(static_cast<double>(posture_a.size() / 3));
}

PoseError ComparePoses(const RigidMotion& pose, const RigidMotion& truth) {
  PoseError e;
  e.translation_mm = (pose.t - truth.t).norm();
  const Eigen::Matrix3d relative = truth.Rotation().transpose() * pose.Rotation();
  // θ from sin θ = ‖axis part‖ and cos θ = (tr − 1)/2: accurate for small angles too.
  const Eigen::Vector3d axis(relative(2, 1) - relative(1, 2), relative(0, 2) - relative(2, 0),
                             relative(1, 0) - relative(0, 1));
  e.rotation_deg = std::atan2(axis.norm() / 2, (relative.trace() - 1) / 2) * 180 / std::numbers::pi;
  return e;
}

double WorldRms(const ShapeModel& model, const Eigen::VectorXd& alpha, const RigidMotion& pose,
                const Eigen::VectorXd& truth_alpha, const RigidMotion& truth_pose) {
  const Eigen::Matrix3Xd a = model.SynthesizePoints(alpha);
  const Eigen::Matrix3Xd b = model.SynthesizePoints(truth_alpha);
  const Eigen::Matrix3Xd wa = (pose.Rotation() * a).colwise() + pose.t;
  const Eigen::Matrix3Xd wb = (truth_pose.Rotation() * b).colwise() + truth_pose.t;
  return (wa - wb).norm() / std::sqrt(static_cast<double>(model.point_count()));
}

}  // namespace plavis::tracker
