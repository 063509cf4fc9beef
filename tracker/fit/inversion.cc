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

namespace {

/// The observed points present (columns without NaN), checked: none infinite, enough of them,
/// a start of the model's size.
std::vector<Eigen::Index> PresentPoints(const ShapeModel& model, const Eigen::Matrix3Xd& observed,
                                        const Inversion* start, const InversionOptions& options) {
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
  return present;
}

/// The least-squares problem of the inversion over the present points: residuals X0 + M_X α
/// posed minus the observed points, plus √prior α, and their Jacobian in (α, t, r).
class InversionProblem {
 public:
  InversionProblem(const ShapeModel& model, const Eigen::Matrix3Xd& observed,
                   const std::vector<Eigen::Index>& present, const InversionOptions& options)
      : p_(static_cast<Eigen::Index>(model.parameter_names().size())),
        m_(static_cast<Eigen::Index>(present.size())),
        n_(options.estimate_pose ? p_ + 6 : p_),
        mean_(3, m_),
        target_(3, m_),
        modes_(3 * m_, p_),
        estimate_pose_(options.estimate_pose),
        root_prior_(std::sqrt(options.prior)) {
    // The present points' rows of X0 and M_X, gathered once.
    for (Eigen::Index k = 0; k < m_; ++k) {
      const Eigen::Index i = present[k];
      mean_.col(k) = model.mean().segment<3>(3 * i);
      target_.col(k) = observed.col(i);
      modes_.middleRows(3 * k, 3) = model.modes().middleRows(3 * i, 3);
    }
  }

  const Eigen::Matrix3Xd& mean() const { return mean_; }
  const Eigen::Matrix3Xd& target() const { return target_; }
  Eigen::Index unknowns() const { return n_; }
  int evaluations() const { return evaluations_; }
  /// The head pose, when it is not estimated.
  void FixPose(const RigidMotion& pose) { fixed_pose_ = pose; }

  void Linearise(const Eigen::VectorXd& v, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
    const Eigen::Index p = p_, m = m_;
    ++evaluations_;
    RigidMotion q = fixed_pose_;
    if (estimate_pose_) {
      q.t = v.segment<3>(p);
      q.r = v.segment<3>(p + 3);
    }
    const Eigen::Matrix3d rot = q.Rotation();
    const Eigen::VectorXd flat = modes_ * v.head(p);
    const Eigen::Matrix3Xd shape = mean_ + Eigen::Map<const Eigen::Matrix3Xd>(flat.data(), 3, m);
    r->resize(3 * m + p);
    for (Eigen::Index k = 0; k < m; ++k) {
      r->segment<3>(3 * k) = rot * shape.col(k) + q.t - target_.col(k);
    }
    r->tail(p) = root_prior_ * v.head(p);
    if (j == nullptr) return;
    j->setZero(3 * m + p, n_);
    const auto d = RotationDerivatives(q.r);
    for (Eigen::Index k = 0; k < m; ++k) {
      j->block(3 * k, 0, 3, p) = rot * modes_.middleRows(3 * k, 3);
      if (estimate_pose_) {
        j->block<3, 3>(3 * k, p).setIdentity();
        for (int a = 0; a < 3; ++a) j->block<3, 1>(3 * k, p + 3 + a) = d[a] * shape.col(k);
      }
    }
    j->block(3 * m, 0, p, p).diagonal().setConstant(root_prior_);
  }

 private:
  Eigen::Index p_, m_, n_;
  Eigen::Matrix3Xd mean_, target_;
  Eigen::MatrixXd modes_;
  RigidMotion fixed_pose_;
  bool estimate_pose_;
  double root_prior_;
  int evaluations_ = 0;
};

}  // namespace

Inversion InvertShapeModel(const ShapeModel& model, const Eigen::Matrix3Xd& observed,
                           const Inversion* start, const InversionOptions& options) {
  options.Check();
  CheckColumns(model, observed);
  const auto p = static_cast<Eigen::Index>(model.parameter_names().size());
  const std::vector<Eigen::Index> present = PresentPoints(model, observed, start, options);

  // The start: the given one, else α = 0 and the rigid alignment of X0 on the observed points.
  RigidMotion pose;
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(p);
  InversionProblem problem(model, observed, present, options);
  if (start != nullptr) {
    alpha = start->alpha;
    pose = start->pose;
  } else if (options.estimate_pose) {
    pose = AlignPoints(problem.mean(), problem.target());
  }
  problem.FixPose(pose);
  Eigen::VectorXd x(problem.unknowns());
  x.head(p) = alpha;
  if (options.estimate_pose) {
    x.segment<3>(p) = pose.t;
    x.segment<3>(p + 3) = pose.r;
  }
  const LevenbergMarquardtResult fit =
      LevenbergMarquardt([&](const Eigen::VectorXd& v, Eigen::VectorXd* r,
                             Eigen::MatrixXd* j) { problem.Linearise(v, r, j); },
                         x, options.lm);

  Inversion out;
  out.alpha = fit.x.head(p);
  out.pose = pose;
  if (options.estimate_pose) {
    out.pose.t = fit.x.segment<3>(p);
    out.pose.r = fit.x.segment<3>(p + 3);
  }
  out.rms_mm = RmsResidual(model, out.alpha, out.pose, observed);
  out.evaluations = problem.evaluations();
  out.points = static_cast<int>(present.size());
  return out;
}

}  // namespace plavis::tracker
