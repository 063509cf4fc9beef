#include "tracker/build/rigid_fit.h"

#include "tracker/build/levenberg_marquardt.h"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.h"
#include "core/text.h"
#include "tracker/build/triangulation.h"

namespace plavis::tracker {

RigidMotion AlignPoints(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  if (from.cols() != to.cols() || from.cols() < 3)
    throw core::InputError(core::Format(
        "AlignPoints: %td and %td points: expected the same number of points, at least 3",
        static_cast<std::ptrdiff_t>(from.cols()), static_cast<std::ptrdiff_t>(to.cols())));
  // Kabsch: with the centred sets A (from) and B (to), Σ ||b_i − R a_i||² = const − 2 tr(R H),
  // H = A Bᵀ = U S Vᵀ, is smallest for R = V D Uᵀ, D = diag(1, 1, sign det(V Uᵀ)) so that
  // det R = +1 (a proper rotation, never a reflection).
  const Eigen::Vector3d from_centre = from.rowwise().mean();
  const Eigen::Vector3d to_centre = to.rowwise().mean();
  const Eigen::Matrix3d h = (from.colwise() - from_centre) * (to.colwise() - to_centre).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  RigidMotion motion;
  motion.r = EulerAngles(r);
  motion.t = to_centre - r * from_centre;
  return motion;
}

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Label {
  const Matrix34* p;
  Eigen::Vector2d image;
  Eigen::Vector3d in_skull;
};

Eigen::Matrix3d Rx(double a) { return EulerRotation(a, 0, 0); }
Eigen::Matrix3d Ry(double a) { return EulerRotation(0, a, 0); }
Eigen::Matrix3d Rz(double a) { return EulerRotation(0, 0, a); }

/// Derivatives of the elementary rotations of eq. 1.2.
Eigen::Matrix3d DRx(double a) {
  Eigen::Matrix3d m;
  m << 0, 0, 0, 0, -std::sin(a), -std::cos(a), 0, std::cos(a), -std::sin(a);
  return m;
}
Eigen::Matrix3d DRy(double a) {
  Eigen::Matrix3d m;
  m << -std::sin(a), 0, std::cos(a), 0, 0, 0, -std::cos(a), 0, -std::sin(a);
  return m;
}
Eigen::Matrix3d DRz(double a) {
  Eigen::Matrix3d m;
  m << -std::sin(a), -std::cos(a), 0, std::cos(a), -std::sin(a), 0, 0, 0, 0;
  return m;
}

RigidMotion Motion(const Vector6d& x) {
  RigidMotion m;
  m.t = x.head<3>();
  m.r = x.tail<3>();
  return m;
}

/// Residuals proj(P, R(r) X + t) − x and their Jacobian in (t, r): d proj / dX' = rows
/// (P1 − u P3, P2 − v P3)(1:3) / s3, dX'/dt = I, dX'/dr_k = (dR/dr_k) X.
void Linearise(const std::vector<Label>& labels, const Eigen::VectorXd& x,
               Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian) {
  const double rx = x(3), ry = x(4), rz = x(5);
  const Eigen::Matrix3d r = Rz(rz) * Ry(ry) * Rx(rx);
  const Eigen::Matrix3d d_rx = Rz(rz) * Ry(ry) * DRx(rx);
  const Eigen::Matrix3d d_ry = Rz(rz) * DRy(ry) * Rx(rx);
  const Eigen::Matrix3d d_rz = DRz(rz) * Ry(ry) * Rx(rx);
  residuals->resize(2 * static_cast<Eigen::Index>(labels.size()));
  jacobian->resize(residuals->size(), 6);
  for (size_t i = 0; i < labels.size(); ++i) {
    const Label& l = labels[i];
    const Matrix34& p = *l.p;
    const Eigen::Vector3d world = r * l.in_skull + x.head<3>();
    const Eigen::Vector3d s = p.leftCols<3>() * world + p.col(3);
    const Eigen::Vector2d projected = s.head<2>() / s.z();
    residuals->segment<2>(2 * i) = projected - l.image;
    Eigen::Matrix<double, 2, 3> d_world;
    d_world.row(0) = (p.block<1, 3>(0, 0) - projected.x() * p.block<1, 3>(2, 0)) / s.z();
    d_world.row(1) = (p.block<1, 3>(1, 0) - projected.y() * p.block<1, 3>(2, 0)) / s.z();
    jacobian->block<2, 3>(2 * i, 0) = d_world;
    jacobian->block<2, 1>(2 * i, 3) = d_world * (d_rx * l.in_skull);
    jacobian->block<2, 1>(2 * i, 4) = d_world * (d_ry * l.in_skull);
    jacobian->block<2, 1>(2 * i, 5) = d_world * (d_rz * l.in_skull);
  }
}

}  // namespace

RigidFitResult FitRigidMotion(const std::string& posture,
                              const std::vector<RigidPointLabels>& points,
                              const RigidMotion* initial) {
  const std::string where = "posture '" + posture + "': ";
  std::vector<Label> labels;
  std::vector<const RigidPointLabels*> usable;  // seen in at least 2 views
  for (const RigidPointLabels& point : points) {
    if (!point.in_skull.allFinite())
      throw core::InputError(where + "rigid point '" + point.name +
                             "': expected finite skull coordinates");
    for (size_t k = 0; k < point.labels.size(); ++k) {
      const auto& [p, image] = point.labels[k];
      if (p == nullptr || !p->allFinite())
        throw core::InputError(
            where + "rigid point '" + point.name +
            core::Format("': label %zu: expected a finite projection matrix", k + 1));
      if (!image.allFinite())
        throw core::InputError(where + "rigid point '" + point.name +
                               core::Format("': label %zu: expected a finite image position, "
                                            "got (",
                                            k + 1) +
                               core::FormatNumber(image.x()) + ", " +
                               core::FormatNumber(image.y()) + ") px");
      labels.push_back({p, image, point.in_skull});
    }
    if (point.labels.size() >= 2) usable.push_back(&point);
  }
  if (labels.size() < 6)
    throw core::InputError(
        where + core::Format("%zu labels of rigid points, need at least 6", labels.size()));
  if (usable.size() < 3)
    throw core::InputError(where + core::Format("%zu rigid point%s seen in at least 2 views, "
                                                "need at least 3",
                                                usable.size(), usable.size() == 1 ? "" : "s"));
  Eigen::Matrix3Xd skull(3, usable.size());
  for (size_t i = 0; i < usable.size(); ++i) skull.col(i) = usable[i]->in_skull;
  const Eigen::Vector3d spread =
      Eigen::JacobiSVD<Eigen::Matrix3Xd>(skull.colwise() - skull.rowwise().mean()).singularValues();
  if (!(spread(1) > 1e-6 * spread(0)))
    throw core::InputError(where +
                           "the rigid points seen in at least 2 views are collinear: expected "
                           "at least 3 points off a line to determine the head rotation");

  RigidMotion start;
  if (initial != nullptr) {
    start = *initial;
  } else {
    // Triangulate each rigid point seen in at least 2 views (eq. 1.7) and align the skull
    // positions onto them.
    Eigen::Matrix3Xd world(3, usable.size());
    for (size_t i = 0; i < usable.size(); ++i) {
      std::vector<Observation> views;
      for (const auto& [p, image] : usable[i]->labels) views.push_back({p, image});
      world.col(i) = Triangulate(usable[i]->name, views).point;
    }
    start = AlignPoints(skull, world);
  }

  // Levenberg-Marquardt on eq. 1.9 (Marquardt's scaling: t in mm and r in radians differ in
  // scale).
  Eigen::VectorXd x0(6);
  x0 << start.t, start.r;
  const LevenbergMarquardtResult lm = LevenbergMarquardt(
      [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
        Eigen::MatrixXd unused;
        Linearise(labels, x, r, j != nullptr ? j : &unused);
      },
      x0);
  RigidFitResult result;
  result.iterations = lm.iterations;
  const Vector6d x = lm.x;
  const double cost = lm.cost;
  result.world_from_skull = Motion(x);
  result.rms_px = std::sqrt(cost / static_cast<double>(labels.size()));
  return result;
}

}  // namespace plavis::tracker
