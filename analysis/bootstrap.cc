#include "analysis/bootstrap.h"

#include <Eigen/Core>
#include <algorithm>
#include <boost/random/binomial_distribution.hpp>
#include <cmath>
#include <cstring>

#include "analysis/entropy.h"
#include "analysis/order_statistics.h"
#include "core/error.h"
#include "core/random.h"
#include "core/text.h"

namespace plavis::analysis {

const char* BootstrapUnitName(BootstrapUnit unit) {
  return unit == BootstrapUnit::kParticipant ? "participant" : "trial";
}

BootstrapUnit ParseBootstrapUnit(const std::string& name, const std::string& option) {
  if (name == "participant") return BootstrapUnit::kParticipant;
  if (name == "trial") return BootstrapUnit::kTrial;
  throw core::InputError(option + ": expected 'participant' or 'trial', got '" + name + "'");
}

namespace {

/// Index of each stimulus's own label among the responses (-1 when it is not a response).
std::vector<int> CorrectColumns(const std::vector<std::string>& stimuli,
                                const std::vector<std::string>& responses) {
  std::vector<int> columns(stimuli.size(), -1);
  for (std::size_t i = 0; i < stimuli.size(); ++i) {
    const auto it = std::find(responses.begin(), responses.end(), stimuli[i]);
    if (it != responses.end()) columns[i] = static_cast<int>(it - responses.begin());
  }
  return columns;
}

/// The rate and T of a matrix, for the bootstrap (no reasons, no allocations beyond the sums).
struct RateAndT {
  double rate;
  std::optional<double> T;
};

RateAndT FastRateAndT(const Eigen::MatrixXd& counts, const std::vector<int>& columns) {
  const double n = counts.sum();
  double correct = 0;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] >= 0) correct += counts(i, columns[i]);
  }
  const Eigen::VectorXd rows = counts.rowwise().sum();
  const Eigen::VectorXd cols = counts.colwise().sum().transpose();
  const double hs = Entropy(rows, n);
  double info = 0;
  for (Eigen::Index i = 0; i < counts.rows(); ++i) {
    for (Eigen::Index j = 0; j < counts.cols(); ++j) {
      const double c = counts(i, j);
      if (c > 0) info += c / n * std::log2(c * n / (rows(i) * cols(j)));
    }
  }
  return {correct / n, hs > 0 ? std::optional<double>(info / hs) : std::nullopt};
}

}  // namespace

void BootstrapOptions::Check() const {
  if (replicates < 100) {
    throw core::InputError("bootstrap replicates: expected at least 100, got " +
                           std::to_string(replicates));
  }
  if (!(level > 0 && level < 1)) {
    throw core::InputError("bootstrap level: expected a coverage in (0, 1), got " +
                           core::FormatNumber(level));
  }
}

namespace {

/// Quantile(sorted values, q) (R's type 7, order_statistics.h) found by selection rather than
/// by a sort: the same two order statistics, the same interpolation. On entry, no element of
/// values[0, from) is above a later one (`from` is the *next of a call at a smaller q, or 0);
/// on return, the same holds for *next = floor(h) + 1.
double SelectQuantile(std::vector<double>& values, std::size_t from, double q, std::size_t* next) {
  const auto [lo, g] = Type7Position(values.size(), q);
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(lo);
  if (lo >= from)
    std::nth_element(values.begin() + static_cast<std::ptrdiff_t>(from), at, values.end());
  const double low = *at;
  const double high = lo + 1 < values.size() ? *std::min_element(at + 1, values.end()) : low;
  *next = lo + 1;
  return Type7Interpolate(low, high, g);
}

/// The percentile interval without sorting every replicate's value (a selection per bound: the
/// same two order statistics, so the same interval as sorting them).
Interval PercentileInterval(std::vector<double> values, double level) {
  if (values.empty()) return {};
  const double alpha = (1 - level) / 2;
  std::size_t next = 0;
  const double low = SelectQuantile(values, 0, alpha, &next);
  const double high = SelectQuantile(values, next, 1 - alpha, &next);
  return {low, high};
}

}  // namespace

BootstrapIntervals Bootstrap(const ConfusionMatrix& matrix, const BootstrapOptions& options) {
  options.Check();
  BootstrapIntervals out;
  if (matrix.Total() <= 0) return out;
  const std::vector<int> columns = CorrectColumns(matrix.stimuli, matrix.responses);
  const Eigen::Index rows = matrix.counts.rows();
  const Eigen::Index cols = matrix.counts.cols();

  core::Rng rng(options.seed);
  std::vector<double> rates, ts;
  rates.reserve(options.replicates);
  ts.reserve(options.replicates);
  Eigen::MatrixXd sample(rows, cols);
  for (int b = 0; b < options.replicates; ++b) {
    // Multinomial draw of each row by conditional binomials: O(responses) per row whatever the
    // number of trials, so large logs bootstrap as fast as small ones. Boost.Random's binomial
    // (BTRD, Hörmann 1993, inversion for small means) is specified algorithmically, so the same
    // seed gives the same interval on every platform, and its set-up is cheap.
    for (Eigen::Index i = 0; i < rows; ++i) {
      long long left = std::llround(matrix.counts.row(i).sum());
      double mass = matrix.counts.row(i).sum();
      for (Eigen::Index j = 0; j < cols; ++j) {
        const double c = matrix.counts(i, j);
        long long k = 0;
        if (left > 0 && c > 0) {
          k = c >= mass
                  ? left
                  : boost::random::binomial_distribution<long long, double>(left, c / mass)(rng);
        }
        sample(i, j) = static_cast<double>(k);
        left -= k;
        mass -= c;
      }
    }
    const RateAndT r = FastRateAndT(sample, columns);
    rates.push_back(r.rate);
    if (r.T) ts.push_back(*r.T);
  }
  out.identification_rate = PercentileInterval(std::move(rates), options.level);
  out.T = PercentileInterval(std::move(ts), options.level);
  return out;
}

// ---- participant unit ---------------------------------------------------------------------------

void ClusteredCounts::AddParticipant(std::vector<std::uint32_t>& scratch,
                                     std::vector<std::uint32_t>& touched) {
  for (const std::uint32_t cell : touched) {
    entries.push_back({cell, scratch[cell]});
    scratch[cell] = 0;
  }
  touched.clear();
  offsets.push_back(entries.size());
}

namespace {

/// DrawParticipants's draws, each passed to `count` (an index in [0, n)).
template <typename Count>
inline void Draw(core::Rng& rng, std::uint32_t n, Count&& count) {
  const std::uint32_t threshold = static_cast<std::uint32_t>(-n) % n;  // 2^32 mod n
  std::uint64_t bits = 0;
  int halves = 0;  // 32-bit halves of `bits` not used yet
  for (std::uint32_t k = 0; k < n;) {
    if (halves == 0) {
      bits = rng();
      halves = 2;
    }
    const auto x = static_cast<std::uint32_t>(bits);
    bits >>= 32;
    --halves;
    const std::uint64_t m = static_cast<std::uint64_t>(x) * n;
    if (static_cast<std::uint32_t>(m) < threshold) continue;  // rejected: the next half
    count(static_cast<std::uint32_t>(m >> 32));
    ++k;
  }
}

}  // namespace

void DrawParticipants(core::Rng& rng, std::uint32_t n, std::uint32_t* counts) {
  Draw(rng, n, [counts](std::uint32_t i) { ++counts[i]; });
}

namespace {

constexpr int kChunk = 64;  ///< replicates computed together (one row of weights per participant)

/// x log2 x for whole numbers x ≥ 0, from a table below 2^16.
class XLog2X {
 public:
  XLog2X() : table_(kTable) {
    for (std::size_t i = 1; i < kTable; ++i) table_[i] = static_cast<double>(i) * std::log2(i);
  }
  double operator()(double x) const {
    const auto i = static_cast<std::size_t>(x);
    return i < kTable ? table_[i] : x * std::log2(x);
  }

 private:
  static constexpr std::size_t kTable = 1 << 16;
  std::vector<double> table_;
};

/// The entries again, cell by cell (the participants of each cell in order).
struct CellEntries {
  std::vector<std::size_t> offsets;  ///< cell c: [offsets[c], offsets[c + 1])
  std::vector<std::uint32_t> participant, count;
};

CellEntries ByCell(const ClusteredCounts& data, std::size_t cells) {
  CellEntries out;
  out.offsets.assign(cells + 1, 0);
  for (const auto& e : data.entries) ++out.offsets[e.cell + 1];
  for (std::size_t c = 0; c < cells; ++c) out.offsets[c + 1] += out.offsets[c];
  out.participant.resize(data.entries.size());
  out.count.resize(data.entries.size());
  std::vector<std::size_t> next(out.offsets.begin(), out.offsets.end() - 1);
  for (std::size_t p = 0; p < data.participants(); ++p) {
    for (std::size_t e = data.offsets[p]; e < data.offsets[p + 1]; ++e) {
      const std::size_t k = next[data.entries[e].cell]++;
      out.participant[k] = static_cast<std::uint32_t>(p);
      out.count[k] = data.entries[e].count;
    }
  }
  return out;
}

// sums[cell][l] = Σ count × weights[p][l] over the cell's entries: replicate l's matrices. The
// 64 lanes stay in registers (GCC vector extensions: 8 or 16 vectors of 8 or 4 lanes) while
// the cell's participants stream by; the clones below use AVX2 and FMA where the processor
// has them (the products and sums are of whole numbers below 2^24 in float, 2^53 in double:
// exact either way).
template <typename Real>
inline void AccumulateCells(const CellEntries& cells, const Real* weights, Real* sums) {
  typedef Real Vector __attribute__((vector_size(64)));
  constexpr int kLanes = 64 / sizeof(Real), kVectors = kChunk / kLanes;
  const std::size_t n = cells.offsets.size() - 1;
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t first = cells.offsets[c], last = cells.offsets[c + 1];
    if (first == last) continue;
    Vector acc[kVectors] = {};
    for (std::size_t e = first; e < last; ++e) {
      const Real* w = weights + static_cast<std::size_t>(cells.participant[e]) * kChunk;
      const Real m = static_cast<Real>(cells.count[e]);
      for (int v = 0; v < kVectors; ++v) {
        Vector x;
        std::memcpy(&x, w + v * kLanes, sizeof(Vector));
        acc[v] += m * x;
      }
    }
    std::memcpy(sums + c * kChunk, acc, sizeof(acc));
  }
}
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void Accumulate(
    const CellEntries& cells, const float* weights, float* sums) {
  AccumulateCells(cells, weights, sums);
}
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void Accumulate(
    const CellEntries& cells, const double* weights, double* sums) {
  AccumulateCells(cells, weights, sums);
}

/// Rate and T of replicate `l` of one group's matrix in `sums` (stimuli × responses cells
/// from `first`), as I = log2 N − (Σ R log R + Σ K log K − Σ c log c) / N and
/// H(s) = log2 N − Σ R log R / N (eq. 5.2, 5.7, 5.8), R and K the row and column sums. False
/// when the replicate's matrix is empty.
template <typename Real>
bool ReplicateRateAndT(const Real* sums, std::size_t first, std::size_t rows, std::size_t cols,
                       const std::vector<int>& correct_columns, int l, const XLog2X& xlogx,
                       std::vector<double>& column_sums, double* rate, std::optional<double>* t) {
  double n = 0, correct = 0, cells = 0, row_terms = 0;
  int rows_used = 0;
  column_sums.assign(cols, 0.0);
  for (std::size_t r = 0; r < rows; ++r) {
    double row = 0;
    const Real* s = sums + (first + r * cols) * kChunk + l;
    for (std::size_t k = 0; k < cols; ++k) {
      const double c = static_cast<double>(s[k * kChunk]);
      if (c == 0) continue;
      row += c;
      column_sums[k] += c;
      cells += xlogx(c);
    }
    if (row == 0) continue;
    ++rows_used;
    if (correct_columns[r] >= 0) correct += static_cast<double>(s[correct_columns[r] * kChunk]);
    n += row;
    row_terms += xlogx(row);
  }
  if (n == 0) return false;
  double column_terms = 0;
  for (const double k : column_sums) column_terms += xlogx(k);
  *rate = correct / n;
  const double log_n = std::log2(n);
  const double hs = log_n - row_terms / n;
  const double info = log_n - (row_terms + column_terms - cells) / n;
  *t = rows_used >= 2 ? std::optional<double>(info / hs) : std::nullopt;
  return true;
}

template <typename Real>
void RunParticipantBootstrap(const ClusteredCounts& data, const BootstrapOptions& options,
                             const std::vector<std::size_t>& participants_in_group,
                             std::vector<std::vector<double>>& rates,
                             std::vector<std::vector<double>>& ts) {
  const std::size_t n_participants = data.participants();
  const std::size_t rows = data.stimuli.size(), cols = data.responses.size();
  const std::vector<int> correct_columns = CorrectColumns(data.stimuli, data.responses);
  const XLog2X xlogx;
  core::Rng rng(options.seed);
  const std::size_t cells_per_group = rows * cols;
  const CellEntries cells = ByCell(data, data.groups * cells_per_group);
  std::vector<Real> weights(n_participants * kChunk), sums(data.groups * cells_per_group * kChunk);
  std::vector<double> column_sums;
  for (int first = 0; first < options.replicates; first += kChunk) {
    const int width = std::min(kChunk, options.replicates - first);
    // Each replicate's draws counted in its lane (whole numbers: exact in float too).
    std::fill(weights.begin(), weights.end(), Real(0));
    for (int l = 0; l < width; ++l) {
      Draw(rng, static_cast<std::uint32_t>(n_participants),
           [&weights, l](std::uint32_t p) { weights[p * kChunk + l] += 1; });
    }
    Accumulate(cells, weights.data(), sums.data());  // cells without entries stay 0
    for (std::size_t g = 0; g < data.sum_of.size(); ++g) {
      if (data.sum_of[g].empty()) continue;
      Real* to = sums.data() + g * cells_per_group * kChunk;
      std::fill(to, to + cells_per_group * kChunk, Real(0));
      for (const std::uint32_t part : data.sum_of[g]) {
        const Real* from = sums.data() + part * cells_per_group * kChunk;
        for (std::size_t k = 0; k < cells_per_group * kChunk; ++k) to[k] += from[k];
      }
    }
    for (std::size_t g = 0; g < data.groups; ++g) {
      if (participants_in_group[g] < 2) continue;
      for (int l = 0; l < width; ++l) {
        double rate;
        std::optional<double> t;
        if (!ReplicateRateAndT(sums.data(), g * rows * cols, rows, cols, correct_columns, l, xlogx,
                               column_sums, &rate, &t)) {
          continue;
        }
        rates[g].push_back(rate);
        if (t) ts[g].push_back(*t);
      }
    }
  }
}

}  // namespace

ParticipantBootstrapResult ParticipantBootstrap(const ClusteredCounts& data,
                                                const BootstrapOptions& options) {
  options.Check();
  const std::size_t cells_per_group = data.stimuli.size() * data.responses.size();
  ParticipantBootstrapResult out;
  out.intervals.resize(data.groups);
  out.participants_in_group.assign(data.groups, 0);
  // Participants per group (a derived group has those of its parts).
  std::vector<std::vector<std::uint32_t>> derived(data.groups);  // part → groups summing it
  for (std::size_t g = 0; g < data.sum_of.size(); ++g) {
    for (const std::uint32_t part : data.sum_of[g])
      derived[part].push_back(static_cast<std::uint32_t>(g));
  }
  std::vector<std::size_t> last_seen(data.groups, ~std::size_t{0});
  const auto see = [&](std::size_t g, std::size_t p) {
    if (last_seen[g] == p) return;
    last_seen[g] = p;
    ++out.participants_in_group[g];
  };
  // Sums stay exact in float while every replicate's count stays below 2^24: a replicate's
  // total is at most (participants) × (the largest participant total).
  double largest = 0;
  for (std::size_t p = 0; p < data.participants(); ++p) {
    double total = 0;
    for (std::size_t e = data.offsets[p]; e < data.offsets[p + 1]; ++e) {
      total += data.entries[e].count;
      const std::size_t g = data.entries[e].cell / cells_per_group;
      see(g, p);
      for (const std::uint32_t d : derived[g]) see(d, p);
    }
    largest = std::max(largest, total);
  }
  if (data.participants() == 0) return out;
  std::vector<std::vector<double>> rates(data.groups), ts(data.groups);
  if (largest * static_cast<double>(data.participants()) < 16777216.0) {
    RunParticipantBootstrap<float>(data, options, out.participants_in_group, rates, ts);
  } else {
    RunParticipantBootstrap<double>(data, options, out.participants_in_group, rates, ts);
  }
  for (std::size_t g = 0; g < data.groups; ++g) {
    out.intervals[g].identification_rate = PercentileInterval(std::move(rates[g]), options.level);
    out.intervals[g].T = PercentileInterval(std::move(ts[g]), options.level);
  }
  return out;
}

}  // namespace plavis::analysis
