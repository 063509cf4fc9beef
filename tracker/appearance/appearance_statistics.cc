#include "tracker/appearance/appearance_statistics.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"

namespace plavis::tracker {

namespace {

bool Present(const PresenceMask& m, Eigen::Index i, Eigen::Index j) {
  return m.size() == 0 || m(i, j) != 0;
}
bool Used(const std::vector<std::uint8_t>& use, Eigen::Index j) {
  return use.empty() || use[static_cast<std::size_t>(j)] != 0;
}

void CheckShapes(const Eigen::MatrixXf& y, const PresenceMask& present,
                 const std::vector<std::uint8_t>& use) {
  if (present.size() != 0 && (present.rows() != y.rows() || present.cols() != y.cols()))
    throw core::InputError("appearance statistics: the presence mask does not match the data");
  if (!use.empty() && static_cast<Eigen::Index>(use.size()) != y.cols())
    throw core::InputError("appearance statistics: the response selection does not match the data");
}

}  // namespace

ExplainedVariance ExplainedByEachParameter(const Eigen::MatrixXd& alpha, const Eigen::MatrixXf& y,
                                           const PresenceMask& present) {
  CheckShapes(y, present, {});
  if (alpha.rows() != y.rows())
    throw core::InputError("appearance statistics: parameters and data have different samples");
  const Eigen::Index n = y.rows(), q = y.cols(), p = alpha.cols();
  ExplainedVariance out{Eigen::MatrixXd::Zero(p, q), Eigen::VectorXd::Zero(q)};
  std::vector<Eigen::Index> rows(n);
  for (Eigen::Index j = 0; j < q; ++j) {
    std::size_t count = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (Present(present, i, j)) rows[count++] = i;
    }
    if (count < 2) continue;
    double mean_y = 0;
    Eigen::VectorXd mean_a = Eigen::VectorXd::Zero(p);
    for (std::size_t k = 0; k < count; ++k) {
      mean_y += y(rows[k], j);
      mean_a += alpha.row(rows[k]).transpose();
    }
    mean_y /= count, mean_a /= count;
    double var_y = 0;
    Eigen::VectorXd cov = Eigen::VectorXd::Zero(p), var_a = Eigen::VectorXd::Zero(p);
    for (std::size_t k = 0; k < count; ++k) {
      const double dy = y(rows[k], j) - mean_y;
      const Eigen::VectorXd da = alpha.row(rows[k]).transpose() - mean_a;
      var_y += dy * dy;
      cov += dy * da;
      var_a += da.cwiseAbs2();
    }
    out.total(j) = var_y / count;
    for (Eigen::Index k = 0; k < p; ++k) {
      if (var_a(k) > 0) out.per_parameter(k, j) = cov(k) * cov(k) / var_a(k) / count;
    }
  }
  return out;
}

VarianceTable VarianceExplained(const Eigen::MatrixXd& alpha, const Eigen::MatrixXf& y,
                                const PresenceMask& present, const Eigen::MatrixXd& beta,
                                const std::vector<std::uint8_t>& use) {
  CheckShapes(y, present, use);
  if (beta.rows() != alpha.cols() + 1 || beta.cols() != y.cols())
    throw core::InputError("appearance statistics: coefficients do not match the data");
  const ExplainedVariance e = ExplainedByEachParameter(alpha, y, present);
  const Eigen::Index n = y.rows(), q = y.cols(), p = alpha.cols();
  VarianceTable out;
  double total = 0;
  Eigen::VectorXd explained = Eigen::VectorXd::Zero(p);
  double ss_res = 0, ss_tot = 0;
  for (Eigen::Index j = 0; j < q; ++j) {
    if (!Used(use, j)) continue;
    total += e.total(j);
    explained += e.per_parameter.col(j);
    double mean = 0;
    int count = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (Present(present, i, j)) mean += y(i, j), ++count;
    }
    if (count < 2) continue;
    mean /= count;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!Present(present, i, j)) continue;
      const double fit = beta(0, j) + alpha.row(i).dot(beta.col(j).tail(p));
      ss_res += (y(i, j) - fit) * (y(i, j) - fit);
      ss_tot += (y(i, j) - mean) * (y(i, j) - mean);
    }
  }
  for (Eigen::Index k = 0; k < p; ++k)
    out.per_parameter_percent.push_back(total > 0 ? 100 * explained(k) / total : 0.0);
  out.cumulative_percent = ss_tot > 0 ? 100 * (1 - ss_res / ss_tot) : 0.0;
  return out;
}

EigenVisemes PrincipalComponents(const Eigen::MatrixXf& y, const PresenceMask& present, int count,
                                 const std::vector<std::uint8_t>& use) {
  CheckShapes(y, present, use);
  const Eigen::Index n = y.rows(), q = y.cols();
  std::vector<Eigen::Index> columns;
  for (Eigen::Index j = 0; j < q; ++j) {
    if (!Used(use, j)) continue;
    bool all = true;
    for (Eigen::Index i = 0; i < n && all; ++i) all = Present(present, i, j);
    if (all) columns.push_back(j);
  }
  EigenVisemes out;
  out.responses = static_cast<int>(columns.size());
  out.directions = Eigen::MatrixXf::Zero(q, std::max(count, 0));
  if (columns.empty() || n < 2 || count <= 0) return out;
  // Centred data (n × used) and its Gram matrix: n is small (the visemes), q large.
  Eigen::MatrixXd centred(n, static_cast<Eigen::Index>(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const Eigen::VectorXd v = y.col(columns[c]).cast<double>();
    centred.col(static_cast<Eigen::Index>(c)) = v.array() - v.mean();
  }
  const Eigen::MatrixXd gram = centred * centred.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram);
  const double trace = gram.trace();
  double cumulative = 0;
  for (int k = 0; k < count && k < n; ++k) {
    const Eigen::Index e = n - 1 - k;  // eigenvalues in increasing order
    const double lambda = std::max(solver.eigenvalues()(e), 0.0);
    const double share = trace > 0 ? 100 * lambda / trace : 0.0;
    cumulative += share;
    out.percent.push_back(share);
    out.cumulative_percent.push_back(cumulative);
    if (lambda <= 0) continue;
    const Eigen::VectorXd direction =
        centred.transpose() * solver.eigenvectors().col(e) / std::sqrt(lambda);
    for (std::size_t c = 0; c < columns.size(); ++c)
      out.directions(columns[c], k) = static_cast<float>(direction(static_cast<Eigen::Index>(c)));
  }
  return out;
}

std::vector<double> RmsPerSample(const Eigen::MatrixXf& y, const PresenceMask& present,
                                 const Eigen::MatrixXf& reference,
                                 const std::vector<std::uint8_t>& use) {
  CheckShapes(y, present, use);
  const bool per_response = reference.rows() == 1 || reference.cols() == 1;
  if (per_response ? reference.size() != y.cols()
                   : (reference.rows() != y.rows() || reference.cols() != y.cols())) {
    throw core::InputError("appearance statistics: the reference does not match the data");
  }
  std::vector<double> out;
  for (Eigen::Index i = 0; i < y.rows(); ++i) {
    double sum = 0;
    int count = 0;
    for (Eigen::Index j = 0; j < y.cols(); ++j) {
      if (!Used(use, j) || !Present(present, i, j)) continue;
      const double r = y(i, j) - (per_response ? reference(j) : reference(i, j));
      sum += r * r, ++count;
    }
    out.push_back(count > 0 ? std::sqrt(sum / count) : NAN);
  }
  return out;
}

PointSelection SelectPoints(const ExplainedVariance& explained, int components,
                            const std::vector<std::uint8_t>& candidate, int per_parameter) {
  const Eigen::Index p = explained.per_parameter.rows();
  const int points = static_cast<int>(candidate.size());
  if (components < 1 ||
      explained.per_parameter.cols() != static_cast<Eigen::Index>(points) * components)
    throw core::InputError("point selection: the explained variances do not match the points");
  PointSelection out;
  out.scores = Eigen::MatrixXd::Zero(p, points);
  for (Eigen::Index k = 0; k < p; ++k) {
    for (int j = 0; j < points; ++j)
      out.scores(k, j) = explained.per_parameter.row(k).segment(j * components, components).sum();
  }
  std::vector<std::uint8_t> chosen(points, 0);
  for (Eigen::Index k = 0; k < p; ++k) {
    std::vector<int> order;
    for (int j = 0; j < points; ++j) {
      if (candidate[j]) order.push_back(j);
    }
    // Best first; ties by point order (deterministic).
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return out.scores(k, a) > out.scores(k, b); });
    if (static_cast<int>(order.size()) > per_parameter) order.resize(per_parameter);
    for (const int j : order) chosen[j] = 1;
    out.per_parameter.push_back(std::move(order));
  }
  for (int j = 0; j < points; ++j) {
    if (chosen[j]) out.points.push_back(j);
  }
  return out;
}

}  // namespace plavis::tracker
