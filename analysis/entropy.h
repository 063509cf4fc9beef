#pragma once
// The plug-in entropy of a table of counts (internal to measures.cc and bootstrap.cc, which
// must compute it with the same arithmetic: the bootstrap's T is the measures' T of a
// resampled matrix).

#include <cmath>

namespace plavis::analysis {

/// -Σ p log2 p over the positive entries of `counts` / n (0 log 0 = 0), in bits: H(s), H(r)
/// and H(M) of thesis eq. 5.2-5.3 for row, column and cell counts.
template <typename Range>
double Entropy(const Range& counts, double n) {
  double h = 0;
  for (const double c : counts) {
    if (c > 0) {
      const double p = c / n;
      h -= p * std::log2(p);
    }
  }
  return h;
}

}  // namespace plavis::analysis
