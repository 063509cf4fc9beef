// Uses plavis::analysis from the installed package: the measures of a 2 × 2 confusion matrix
// whose values follow by hand. Exits 0 only when they are right.
//
//   counts | a  b        N = 8, p(s) = p(r) = ½, so H(s) = 1 bit; the error rate ε = ¼;
//      a   | 3  1        I(s;r) = H(s) − H(s|r) = 1 − H_b(¼)
//      b   | 1  3               = 1 + ¼ log2 ¼ + ¾ log2 ¾ = 1 − 0.5 − 0.311278 = 0.188722 bit
//                         T = I / H(s) = 0.188722 (thesis eq. 5.7-5.8).
#include <cmath>
#include <cstdio>

#include "analysis/measures.h"

int main() {
  using plavis::analysis::ConfusionMatrix;
  ConfusionMatrix matrix = ConfusionMatrix::Zero({"a", "b"}, {"a", "b"});
  matrix.counts << 3, 1, 1, 3;
  const plavis::analysis::MatrixMeasures m = plavis::analysis::ComputeMeasures(matrix);
  const double expected_I = 1.0 + 0.25 * std::log2(0.25) + 0.75 * std::log2(0.75);
  const bool ok = m.n == 8 && m.error_rate.value && std::abs(*m.error_rate.value - 0.25) < 1e-12 &&
                  m.I.value && std::abs(*m.I.value - expected_I) < 1e-12 &&
                  std::abs(expected_I - 0.188722) < 1e-6 && m.T.value &&
                  std::abs(*m.T.value - expected_I) < 1e-12;
  std::printf("plavis::analysis from the installed package: N = %g, I = %.6f bit, T = %.6f: %s\n",
              m.n, m.I.value.value_or(-1), m.T.value.value_or(-1), ok ? "as by hand" : "WRONG");
  return ok ? 0 : 1;
}
