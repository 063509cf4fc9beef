#include "tracker/build/triangulation.h"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

namespace {

/// Rows of eq. 1.7 for one view, and the reprojection residual: with s = P (X, 1),
/// u = s1/s3 and d(u)/dX = (P1,1:3 − u P3,1:3) / s3, i.e. the row of eq. 1.7 divided by s3.
struct ViewTerms {
  Eigen::Matrix<double, 2, 3> rows;  ///< left-hand side of eq. 1.7
  Eigen::Vector2d rhs;               ///< right-hand side of eq. 1.7
};

ViewTerms Terms(const Matrix34& p, const Eigen::Vector2d& x) {
  ViewTerms t;
  t.rows.row(0) = p.block<1, 3>(0, 0) - x.x() * p.block<1, 3>(2, 0);
  t.rows.row(1) = p.block<1, 3>(1, 0) - x.y() * p.block<1, 3>(2, 0);
  t.rhs << x.x() * p(2, 3) - p(0, 3), x.y() * p(2, 3) - p(1, 3);
  return t;
}

double SquaredReprojection(const std::vector<Observation>& views, const Eigen::Vector3d& x) {
  double sum = 0;
  for (const Observation& o : views) {
    const Eigen::Vector3d s = o.P->leftCols<3>() * x + o.P->col(3);
    sum += (s.head<2>() / s.z() - o.image).squaredNorm();
  }
  return sum;
}

}  // namespace

TriangulationResult Triangulate(const std::string& point, const std::vector<Observation>& views,
                                bool refine) {
  const std::string where = "point '" + point + "': ";
  if (views.size() < 2)
    throw core::InputError(where + core::Format("seen in %zu view%s, needs at least 2",
                                                views.size(), views.size() == 1 ? "" : "s"));
  for (size_t i = 0; i < views.size(); ++i) {
    const Observation& o = views[i];
    if (o.P == nullptr)
      throw core::InputError(where + core::Format("view %zu has no projection matrix", i + 1));
    if (!o.P->allFinite())
      throw core::InputError(where +
                             core::Format("view %zu: expected a finite projection matrix", i + 1));
    if (!o.image.allFinite())
      throw core::InputError(where +
                             core::Format("view %zu: expected a finite image position, "
                                          "got (",
                                          i + 1) +
                             core::FormatNumber(o.image.x()) + ", " +
                             core::FormatNumber(o.image.y()) + ") px");
  }

  // eq. 1.7: two rows per view, solved in the least-squares sense.
  const Eigen::Index n = static_cast<Eigen::Index>(views.size());
  Eigen::MatrixX3d a(2 * n, 3);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const ViewTerms t = Terms(*views[i].P, views[i].image);
    a.middleRows<2>(2 * i) = t.rows;
    b.segment<2>(2 * i) = t.rhs;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixX3d> qr(a.rows(), 3);
  qr.setThreshold(1e-10);  // relative to the largest pivot
  qr.compute(a);
  if (qr.rank() < 3)
    throw core::InputError(where +
                           "the lines of sight of its views are parallel: expected views from "
                           "different camera positions");
  Eigen::Vector3d x = qr.solve(b);
  double cost = SquaredReprojection(views, x);

  if (refine) {
    // Gauss-Newton on Σ ||x_i − proj_i(X)||²; a step that does not decrease the cost ends it.
    constexpr int kMaxSteps = 10;
    for (int step = 0; step < kMaxSteps && cost > 0; ++step) {
      Eigen::MatrixX3d j(2 * n, 3);
      Eigen::VectorXd r(2 * n);
      for (Eigen::Index i = 0; i < n; ++i) {
        const Matrix34& p = *views[i].P;
        const Eigen::Vector3d s = p.leftCols<3>() * x + p.col(3);
        const Eigen::Vector2d projected = s.head<2>() / s.z();
        r.segment<2>(2 * i) = projected - views[i].image;
        j.middleRows<2>(2 * i) = Terms(p, projected).rows / s.z();
      }
      const Eigen::Vector3d delta = j.colPivHouseholderQr().solve(-r);
      const Eigen::Vector3d candidate = x + delta;
      const double new_cost = SquaredReprojection(views, candidate);
      if (!(new_cost < cost)) break;
      x = candidate;
      const double decrease = cost - new_cost;
      cost = new_cost;
      if (decrease <= 1e-12 * (cost + decrease)) break;
    }
  }
  return {x, std::sqrt(cost / static_cast<double>(n))};
}

}  // namespace plavis::tracker
