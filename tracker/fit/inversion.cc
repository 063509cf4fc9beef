#include "tracker/fit/inversion.h"

#include <array>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "tracker/build/rigid_fit.h"

namespace plavis::tracker {
namespace {

bool Present(const Eigen::Matrix3Xd& observed, Eigen::Index i) { return !observed.col(i).hasNaN(); }

/// ∂R/∂rx, ∂R/∂ry, ∂R/∂rz of R = Rz Ry Rx (eq. 1.2).
std::array<Eigen::Matrix3d, 3> RotationDerivatives(const Eigen::Vector3d& r) {
  const double cx = std::cos(r.x()), sx = std::sin(r.x());
  const double cy = std::cos(r.y()), sy = std::sin(r.y());
  const double cz = std::cos(r.z()), sz = std::sin(r.z());
  Eigen::Matrix3d x, y, z, dx, dy, dz;
  x << 1, 0, 0, 0, cx, -sx, 0, sx, cx;
  y << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
  z << cz, -sz, 0, sz, cz, 0, 0, 0, 1;
  dx << 0, 0, 0, 0, -sx, -cx, 0, cx, -sx;
  dy << -sy, 0, cy, 0, 0, 0, -cy, 0, -sy;
  dz << -sz, -cz, 0, cz, -sz, 0, 0, 0, 0;
  return {z * y * dx, z * dy * x, dz * y * x};
}

void CheckColumns(const ShapeModel& model, const Eigen::Matrix3Xd& observed) {
  if (observed.cols() != model.point_count()) {
    throw core::InputError(core::Format("observed points: %ld columns for a model of %d points",
                                        static_cast<long>(observed.cols()), model.point_count()));
  }
}

}  // namespace

void InversionOptions::Check() const {
  if (!(prior >= 0) || !std::isfinite(prior)) {
    throw core::InputError(
        core::Format("inversion: prior = %g, expected a finite number >= 0", prior));
  }
  if (lm.max_iterations < 1) {
    throw core::InputError(
        core::Format("inversion: lm.max_iterations = %d, expected >= 1", lm.max_iterations));
  }
  if (!(lm.relative_decrease >= 0)) {
    throw core::InputError(
        core::Format("inversion: lm.relative_decrease = %g, expected >= 0", lm.relative_decrease));
  }
}

Eigen::Matrix3Xd PosedPoints(const ShapeModel& model, const Eigen::VectorXd& alpha,
                             const RigidMotion& pose) {
  return (pose.Rotation() * model.SynthesizePoints(alpha)).colwise() + pose.t;
}

double RmsResidual(const ShapeModel& model, const Eigen::VectorXd& alpha, const RigidMotion& pose,
                   const Eigen::Matrix3Xd& observed) {
  CheckColumns(model, observed);
  const Eigen::Matrix3Xd posed = PosedPoints(model, alpha, pose);
  double sum = 0;
  int n = 0;
  for (Eigen::Index i = 0; i < observed.cols(); ++i) {
    if (!Present(observed, i)) continue;
    sum += (posed.col(i) - observed.col(i)).squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : std::nan("");
}

Inversion InvertShapeModel(const ShapeModel& model, const Eigen::Matrix3Xd& observed,
                           const Inversion* start, const InversionOptions& options) {
  options.Check();
  CheckColumns(model, observed);
  const int n_points = model.point_count();
  const auto p = static_cast<Eigen::Index>(model.parameter_names().size());
  std::vector<Eigen::Index> present;
  for (Eigen::Index i = 0; i < n_points; ++i) {
    for (int a = 0; a < 3; ++a) {
      if (std::isinf(observed(a, i))) {
        throw core::InputError("observed points: point '" + model.points()[i].name +
                               "' has an infinite coordinate");
      }
    }
    if (Present(observed, i)) present.push_back(i);
  }
  const auto m = static_cast<Eigen::Index>(present.size());
  const int needed = options.estimate_pose ? 3 : 1;
  if (m < needed) {
    throw core::InputError(core::Format(
        "observed points: %ld present (columns without NaN), at least %d needed%s",
        static_cast<long>(m), needed, options.estimate_pose ? " to estimate the pose" : ""));
  }
  if (start != nullptr && start->alpha.size() != p) {
    throw core::InputError(core::Format("inversion start: %ld parameter values for %ld",
                                        static_cast<long>(start->alpha.size()),
                                        static_cast<long>(p)));
  }

  // The present points' rows of X0 and M_X, gathered once.
  Eigen::Matrix3Xd mean(3, m), target(3, m);
  Eigen::MatrixXd modes(3 * m, p);
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Index i = present[k];
    mean.col(k) = model.mean().segment<3>(3 * i);
    target.col(k) = observed.col(i);
    modes.middleRows(3 * k, 3) = model.modes().middleRows(3 * i, 3);
  }

  RigidMotion pose;
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(p);
  if (start != nullptr) {
    alpha = start->alpha;
    pose = start->pose;
  } else if (options.estimate_pose) {
    pose = AlignPoints(mean, target);
  }
  const RigidMotion fixed_pose = pose;
  const Eigen::Index n = options.estimate_pose ? p + 6 : p;
  Eigen::VectorXd x(n);
  x.head(p) = alpha;
  if (options.estimate_pose) {
    x.segment<3>(p) = pose.t;
    x.segment<3>(p + 3) = pose.r;
  }

  const double root_prior = std::sqrt(options.prior);
  int evaluations = 0;
  const auto linearise = [&](const Eigen::VectorXd& v, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
    ++evaluations;
    RigidMotion q = fixed_pose;
    if (options.estimate_pose) {
      q.t = v.segment<3>(p);
      q.r = v.segment<3>(p + 3);
    }
    const Eigen::Matrix3d rot = q.Rotation();
    const Eigen::VectorXd flat = modes * v.head(p);
    const Eigen::Matrix3Xd shape = mean + Eigen::Map<const Eigen::Matrix3Xd>(flat.data(), 3, m);
    r->resize(3 * m + p);
    for (Eigen::Index k = 0; k < m; ++k) {
      r->segment<3>(3 * k) = rot * shape.col(k) + q.t - target.col(k);
    }
    r->tail(p) = root_prior * v.head(p);
    if (j == nullptr) return;
    j->setZero(3 * m + p, n);
    const auto d = RotationDerivatives(q.r);
    for (Eigen::Index k = 0; k < m; ++k) {
      j->block(3 * k, 0, 3, p) = rot * modes.middleRows(3 * k, 3);
      if (options.estimate_pose) {
        j->block<3, 3>(3 * k, p).setIdentity();
        for (int a = 0; a < 3; ++a) j->block<3, 1>(3 * k, p + 3 + a) = d[a] * shape.col(k);
      }
    }
    j->block(3 * m, 0, p, p).diagonal().setConstant(root_prior);
  };
  const LevenbergMarquardtResult fit = LevenbergMarquardt(linearise, x, options.lm);

  Inversion out;
  out.alpha = fit.x.head(p);
  out.pose = fixed_pose;
  if (options.estimate_pose) {
    out.pose.t = fit.x.segment<3>(p);
    out.pose.r = fit.x.segment<3>(p + 3);
  }
  out.rms_mm = RmsResidual(model, out.alpha, out.pose, observed);
  out.evaluations = evaluations;
  out.points = static_cast<int>(m);
  return out;
}

}  // namespace plavis::tracker
