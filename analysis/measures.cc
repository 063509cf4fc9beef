#include "analysis/measures.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "analysis/entropy.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {
namespace {

template <typename Range>
int CountPositive(const Range& counts) {
  int m = 0;
  for (const double c : counts) m += c > 0 ? 1 : 0;
  return m;
}

/// Index of each stimulus's own label among the responses (-1 when it is not a response).
std::vector<int> CorrectColumns(const ConfusionMatrix& m) {
  std::vector<int> columns(m.stimuli.size());
  for (std::size_t i = 0; i < m.stimuli.size(); ++i) columns[i] = m.ResponseIndex(m.stimuli[i]);
  return columns;
}

double CorrectCount(const ConfusionMatrix& m, const std::vector<int>& columns) {
  double correct = 0;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] >= 0) correct += m.counts(i, columns[i]);
  }
  return correct;
}

/// eq. 5.7: I = Σ p(s,r) log2(p(s,r) / (p(s) p(r))) = H(s) + H(r) - H(M).
double Information(const Eigen::MatrixXd& M, double n, const Eigen::VectorXd& rows,
                   const Eigen::VectorXd& columns) {
  double info = 0;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      const double c = M(i, j);
      if (c > 0) info += c / n * std::log2(c * n / (rows(i) * columns(j)));
    }
  }
  return info;
}

}  // namespace

Measured RelativeTransmission(const ConfusionMatrix& matrix) {
  const Eigen::MatrixXd& M = matrix.counts;
  const double n = M.sum();
  if (n <= 0) return Measured::Null("no trials");
  const Eigen::VectorXd rows = M.rowwise().sum();
  const double hs = Entropy(rows, n);
  if (!(hs > 0)) return Measured::Null("H(s) = 0: a single stimulus carries no information");
  const Eigen::VectorXd columns = M.colwise().sum().transpose();
  return Measured::Of(Information(M, n, rows, columns) / hs);  // eq. 5.8
}

MatrixMeasures ComputeMeasures(const ConfusionMatrix& matrix) {
  MatrixMeasures out;
  const Eigen::MatrixXd& M = matrix.counts;
  const double n = M.sum();
  out.n = n;
  const std::vector<int> columns = CorrectColumns(matrix);

  // Per-stimulus rates: an empty row has no rate.
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    const double row = M.row(i).sum();
    if (row <= 0) {
      out.stimulus_rate.push_back(
          Measured::Null("no trials for stimulus '" + matrix.stimuli[i] + "'"));
    } else {
      const double correct = columns[i] >= 0 ? M(i, columns[i]) : 0.0;
      out.stimulus_rate.push_back(Measured::Of(correct / row));
    }
  }

  if (n <= 0) {
    const Measured none = Measured::Null("no trials");
    out.identification_rate = out.error_rate = out.H_s = out.H_r = out.H_M = out.H_error = none;
    out.I = out.T = out.error_dispersion = out.I_miller_madow = out.T_miller_madow = none;
    return out;
  }

  const Eigen::VectorXd p_s_counts = M.rowwise().sum();
  const Eigen::VectorXd p_r_counts = M.colwise().sum().transpose();
  const double correct = CorrectCount(matrix, columns);
  const double epsilon = (n - correct) / n;  // eq. 5.4: Σ_{s≠r} p(s,r)

  const double hs = Entropy(p_s_counts, n);  // eq. 5.2
  const double hr = Entropy(p_r_counts, n);
  const double hm = Entropy(M.reshaped(), n);     // eq. 5.3
  const double he = (epsilon > 0 && epsilon < 1)  // eq. 5.5
                        ? -epsilon * std::log2(epsilon) - (1 - epsilon) * std::log2(1 - epsilon)
                        : 0.0;
  const double info = Information(M, n, p_s_counts, p_r_counts);

  out.identification_rate = Measured::Of(correct / n);
  out.error_rate = Measured::Of(epsilon);
  out.H_s = Measured::Of(hs);
  out.H_r = Measured::Of(hr);
  out.H_M = Measured::Of(hm);
  out.H_error = Measured::Of(he);
  out.I = Measured::Of(info);
  out.T = hs > 0 ? Measured::Of(info / hs)  // eq. 5.8
                 : Measured::Null("H(s) = 0: a single stimulus carries no information");
  // eq. 5.6 (van Son 1995). At ε = 1 every answer is an error and d_s = 2^(H(M) - H(s)) is the
  // effective number of response categories per stimulus: still defined.
  out.error_dispersion = epsilon > 0
                             ? Measured::Of(std::exp2((hm - hs - he) / epsilon))
                             : Measured::Null("error rate = 0: no errors, so no error dispersion");

  // Miller-Madow: each plug-in entropy estimated from the responses gains (m - 1) / (2 N ln 2)
  // bits, m = occupied cells. H(s) is fixed by the design (p(s) is known, 5.4.2.2) and is not
  // corrected, so I_MM = H(s) + H_MM(r) - H_MM(M).
  const double k = 1.0 / (2 * n * std::log(2.0));
  const int mr = CountPositive(p_r_counts);
  const int msr = CountPositive(M.reshaped());
  const double info_mm = info + k * ((mr - 1) - (msr - 1));
  out.I_miller_madow = Measured::Of(info_mm);
  out.T_miller_madow = hs > 0
                           ? Measured::Of(info_mm / hs)
                           : Measured::Null("H(s) = 0: a single stimulus carries no information");
  return out;
}

Eigen::MatrixXd Similarity(const ConfusionMatrix& matrix) {
  // eq. 5.12 with the thesis's M_ki (response k, stimulus i) = our counts(i, k):
  // ½ (a + b - |a - b|) = min(a, b).
  const Eigen::MatrixXd& M = matrix.counts;
  const Eigen::Index n = M.rows();
  Eigen::MatrixXd s(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i; j < n; ++j) {
      s(i, j) = s(j, i) = M.row(i).cwiseMin(M.row(j)).sum();
    }
  }
  return s;
}

Eigen::MatrixXd Dissimilarity(const Eigen::MatrixXd& similarity) {
  const double max_s = similarity.size() > 0 ? similarity.maxCoeff() : 0.0;
  if (!(max_s > 0)) {
    throw core::InputError("dissimilarity: the similarity matrix is all zero (no trials)");
  }
  return (1.0 - similarity.array() / max_s).matrix();  // eq. 5.13
}

}  // namespace plavis::analysis
