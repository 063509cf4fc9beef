#include "tracker/build/calibration.h"

#include "tracker/build/levenberg_marquardt.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/error_context.h"
#include "core/text.h"

namespace plavis::tracker {

void CalibrationOptions::Check() const {
  if (method != DltMethod::kThesis && method != DltMethod::kNormalised)
    throw core::InputError(
        core::Format("method: expected kThesis or kNormalised, got %d", static_cast<int>(method)));
  if (max_iterations < 1)
    throw core::InputError(
        core::Format("max_iterations: expected at least 1, got %d", max_iterations));
  if (!(coplanarity_threshold >= 0 && coplanarity_threshold < 1))
    throw core::InputError(
        "coplanarity_threshold: expected a ratio of singular values in [0, 1), got " +
        core::FormatNumber(coplanarity_threshold));
}

namespace {

using Vector11d = Eigen::Matrix<double, 11, 1>;

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

std::string Triple(const Eigen::Vector3d& x) {
  return "(" + core::FormatNumber(x.x()) + ", " + core::FormatNumber(x.y()) + ", " +
         core::FormatNumber(x.z()) + ")";
}
std::string Pair(const Eigen::Vector2d& x) {
  return "(" + core::FormatNumber(x.x()) + ", " + core::FormatNumber(x.y()) + ")";
}

/// The 11 free entries P11..P33 (row major, P34 excluded) and back, P34 = 1.
Vector11d FreeEntries(const Matrix34& p) {
  Vector11d x;
  for (int k = 0; k < 11; ++k) x(k) = p(k / 4, k % 4);
  return x;
}
Matrix34 FromFreeEntries(const Vector11d& x) {
  Matrix34 p;
  for (int k = 0; k < 11; ++k) p(k / 4, k % 4) = x(k);
  p(2, 3) = 1;
  return p;
}

/// Reprojection residuals proj(P, X_i) − x_i, stacked (u, v) per correspondence (eq. 1.5).
Eigen::VectorXd Residuals(const Matrix34& p, const std::vector<Correspondence>& points) {
  Eigen::VectorXd r(2 * points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d s = p.leftCols<3>() * points[i].world + p.col(3);
    r(2 * i) = s.x() / s.z() - points[i].image.x();
    r(2 * i + 1) = s.y() / s.z() - points[i].image.y();
  }
  return r;
}

/// d residuals / d (P11..P33): u = a/w with a = P1·X̃, w = P3·X̃, so du/dP1j = X̃j / w and
/// du/dP3j = −u X̃j / w (j < 3 for P3, P34 being fixed); likewise for v with P2.
Eigen::MatrixXd Jacobian(const Matrix34& p, const std::vector<Correspondence>& points) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(2 * points.size(), 11);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector4d x = points[i].world.homogeneous();
    const Eigen::Vector3d s = p * x;
    const double w = s.z();
    const double u = s.x() / w, v = s.y() / w;
    j.block<1, 4>(2 * i, 0) = x.transpose() / w;
    j.block<1, 4>(2 * i + 1, 4) = x.transpose() / w;
    j.block<1, 3>(2 * i, 8) = -u * x.head<3>().transpose() / w;
    j.block<1, 3>(2 * i + 1, 8) = -v * x.head<3>().transpose() / w;
  }
  return j;
}

/// eq. 1.6: for each correspondence the two rows
///   (X Y Z 1 0 0 0 0 −uX −uY −uZ) p = u P34,   (0 0 0 0 X Y Z 1 −vX −vY −vZ) p = v P34
/// in p = (P11 .. P33), with P34 = 1, solved in the least-squares sense on raw coordinates.
Matrix34 ThesisDlt(const std::vector<Correspondence>& points) {
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 11);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& x = points[i].world;
    const double u = points[i].image.x(), v = points[i].image.y();
    a.block<1, 3>(2 * i, 0) = x.transpose();
    a(2 * i, 3) = 1;
    a.block<1, 3>(2 * i + 1, 4) = x.transpose();
    a(2 * i + 1, 7) = 1;
    a.block<1, 3>(2 * i, 8) = -u * x.transpose();
    a.block<1, 3>(2 * i + 1, 8) = -v * x.transpose();
    b(2 * i) = u;
    b(2 * i + 1) = v;
  }
  const Vector11d p = a.colPivHouseholderQr().solve(b);
  return FromFreeEntries(p);
}

/// Hartley's normalised DLT (Hartley & Zisserman, Multiple View Geometry, algorithm 7.1):
/// image points translated to their centroid and scaled to a mean distance √2, world points to
/// a mean distance √3; the 2n × 12 homogeneous system is solved by SVD (right singular vector
/// of the smallest singular value) and the result denormalised, P = T⁻¹ P̃ U.
Matrix34 NormalisedDlt(const std::vector<Correspondence>& points) {
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::Vector2d image_centre = Eigen::Vector2d::Zero();
  Eigen::Vector3d world_centre = Eigen::Vector3d::Zero();
  for (const Correspondence& c : points) {
    image_centre += c.image;
    world_centre += c.world;
  }
  image_centre /= static_cast<double>(n);
  world_centre /= static_cast<double>(n);
  double image_spread = 0, world_spread = 0;
  for (const Correspondence& c : points) {
    image_spread += (c.image - image_centre).norm();
    world_spread += (c.world - world_centre).norm();
  }
  const double image_scale = std::sqrt(2.0) * static_cast<double>(n) / image_spread;
  const double world_scale = std::sqrt(3.0) * static_cast<double>(n) / world_spread;

  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 12);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector4d x = (world_scale * (points[i].world - world_centre)).homogeneous();
    const Eigen::Vector2d y = image_scale * (points[i].image - image_centre);
    a.block<1, 4>(2 * i, 0) = x.transpose();
    a.block<1, 4>(2 * i, 8) = -y.x() * x.transpose();
    a.block<1, 4>(2 * i + 1, 4) = x.transpose();
    a.block<1, 4>(2 * i + 1, 8) = -y.y() * x.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(11);
  Matrix34 normalised;
  for (int k = 0; k < 12; ++k) normalised(k / 4, k % 4) = h(k);

  Eigen::Matrix3d t_inverse = Eigen::Matrix3d::Identity();  // image: x = T⁻¹ x̃
  t_inverse.topLeftCorner<2, 2>() /= image_scale;
  t_inverse.topRightCorner<2, 1>() = image_centre;
  Eigen::Matrix4d u = Eigen::Matrix4d::Identity();  // world: X̃ = U X
  u.topLeftCorner<3, 3>() *= world_scale;
  u.topRightCorner<3, 1>() = -world_scale * world_centre;
  return t_inverse * normalised * u;
}

struct Refined {
  Matrix34 p;
  int iterations = 0;
};

/// Levenberg-Marquardt on the 2D reprojection error over P11..P33 (P34 = 1); the columns of
/// the Jacobian are scaled to unit norm, since the entries of P differ by orders of magnitude.
Refined Refine(const Matrix34& start, const std::vector<Correspondence>& points,
               int max_iterations) {
  LevenbergMarquardtOptions options;
  options.max_iterations = max_iterations;
  const LevenbergMarquardtResult lm = LevenbergMarquardt(
      [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
        const Matrix34 p = FromFreeEntries(x);
        *r = Residuals(p, points);
        if (j != nullptr) *j = Jacobian(p, points);
      },
      FreeEntries(start), options);
  return {FromFreeEntries(lm.x), lm.iterations};
}

}  // namespace

CalibrationResult Calibrate(const std::string& camera, const std::vector<Correspondence>& points,
                            const CalibrationOptions& options) {
  const std::string where = "camera " + Quoted(camera) + ": ";
  core::WithContext(where, [&] { options.Check(); });
  if (points.size() < 6)
    throw core::InputError(where +
                           core::Format("%zu correspondences, need at least 6", points.size()));
  for (const Correspondence& c : points) {
    if (!c.world.allFinite() || !c.image.allFinite())
      throw core::InputError(where + "point " + Quoted(c.point) +
                             ": expected finite coordinates, got world " + Triple(c.world) +
                             " mm, image " + Pair(c.image) + " px");
  }
  // Coplanarity: singular values of the centred 3D points. For points on a plane a·X = d, every
  // P + v (aᵀ, −d) (v any 3-vector) projects them alike: the DLT is rank deficient.
  Eigen::Matrix3Xd centred(3, points.size());
  for (size_t i = 0; i < points.size(); ++i) centred.col(i) = points[i].world;
  centred.colwise() -= centred.rowwise().mean();
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  const double ratio = sv(0) > 0 ? sv(2) / sv(0) : 0;
  if (!(ratio >= options.coplanarity_threshold) || sv(0) == 0)
    throw core::InputError(
        where +
        "the 3D points are coplanar: the DLT needs a non-planar calibration object "
        "(smallest/largest singular value of the centred points " +
        core::Format("%.3g", ratio) + ", threshold " +
        core::FormatNumber(options.coplanarity_threshold) + ")");

  Matrix34 p;
  if (options.method == DltMethod::kThesis) {
    p = ThesisDlt(points);
  } else {
    p = NormalisedDlt(points);
    // P34 = 1 as the thesis: impossible when the world origin lies on the camera's focal
    // plane (P34 = P3 · (0, 0, 0, 1) = 0).
    if (!(std::abs(p(2, 3)) > 1e-9 * p.norm()))
      throw core::InputError(where +
                             "P34 is zero (the world origin lies on the camera's focal plane): "
                             "expected an origin in front of the camera to scale P34 = 1");
    p /= p(2, 3);
  }
  if (!p.allFinite())
    throw core::InputError(where +
                           "the DLT gives a non-finite P: expected a non-degenerate "
                           "calibration object");

  CalibrationResult result;
  if (options.refine) {
    const Refined refined = Refine(p, points, options.max_iterations);
    p = refined.p;
    result.iterations = refined.iterations;
  }
  result.P = p;
  const Eigen::VectorXd r = Residuals(p, points);
  result.residual_px.resize(points.size());
  double sum = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    result.residual_px[i] = std::hypot(r(2 * i), r(2 * i + 1));
    sum += r(2 * i) * r(2 * i) + r(2 * i + 1) * r(2 * i + 1);
  }
  result.rms_px = std::sqrt(sum / static_cast<double>(points.size()));
  return result;
}

}  // namespace plavis::tracker
