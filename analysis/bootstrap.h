#pragma once
// Seeded percentile-bootstrap intervals of the identification rate and of T (eq. 5.8), with two
// resampling units: the trials of a matrix (its stimulus rows redrawn), or the participants of
// a log (a cluster bootstrap: whole participants drawn with replacement).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/confusion.h"
#include "core/random.h"

namespace plavis::analysis {

/// What one bootstrap replicate redraws.
enum class BootstrapUnit {
  kParticipant,  ///< participants with replacement, each with all their trials
  kTrial,        ///< each stimulus row of a matrix as a multinomial with its total
};
/// "participant" / "trial".
const char* BootstrapUnitName(BootstrapUnit unit);
/// The inverse; throws InputError naming `option` for another name.
BootstrapUnit ParseBootstrapUnit(const std::string& name, const std::string& option);

struct BootstrapOptions {
  int replicates = 2000;                    ///< number of resampled matrices
  double level = 0.95;                      ///< two-sided coverage of the percentile interval
  std::uint64_t seed = core::kDefaultSeed;  ///< same seed → same interval
  /// Throws core::InputError naming the bad field and what is expected.
  void Check() const;
};

/// A percentile interval; null when undefined (e.g. N = 0).
struct Interval {
  std::optional<double> low, high;
};

struct BootstrapIntervals {
  Interval identification_rate;
  Interval T;
};

/// Trial unit. Each replicate redraws every stimulus row as a multinomial with the row's total
/// and its observed response proportions (the number of presentations of each stimulus is
/// fixed by the design), by conditional binomials (Boost.Random's binomial on the project's
/// Rng), then recomputes the measures: the same seed gives the same interval.
BootstrapIntervals Bootstrap(const ConfusionMatrix& matrix, const BootstrapOptions& options);

/// Several matrices over the same labels (e.g. every condition × SNR of a log), split by
/// participant: the data of the participant bootstrap.
struct ClusteredCounts {
  std::vector<std::string> stimuli, responses;  ///< the labels of every group's matrix
  std::size_t groups = 0;
  /// A participant's count in one cell of one group's matrix:
  /// cell = (group × stimuli + row) × responses + column.
  struct Entry {
    std::uint32_t cell;
    std::uint32_t count;
  };
  std::vector<Entry> entries;              ///< participant by participant
  std::vector<std::size_t> offsets = {0};  ///< participant p: entries[offsets[p], offsets[p+1])
  /// Groups whose matrix is the sum of other groups' matrices (a coarser grouping, e.g. the
  /// conditions pooled over SNRs): sum_of[g] lists them; empty for a group with entries of
  /// its own. Empty, or one list per group.
  std::vector<std::vector<std::uint32_t>> sum_of;
  std::size_t participants() const { return offsets.size() - 1; }
  /// Appends the next participant's entries from a dense scratch of groups × stimuli ×
  /// responses counts whose non-zero cells are listed (once each) in `touched`; zeroes both.
  void AddParticipant(std::vector<std::uint32_t>& scratch, std::vector<std::uint32_t>& touched);
};

/// The participant bootstrap's draws for one replicate: n indices uniform in [0, n), two from
/// each 64-bit output of `rng` (its low 32 bits, then its high 32 bits), each mapped by
/// Lemire's multiply-and-reject on 32 bits (a rejected half is replaced by the next half);
/// counts[i] += 1 for every draw of i. Requires 0 < n < 2^32.
void DrawParticipants(core::Rng& rng, std::uint32_t n, std::uint32_t* counts);

/// Participant unit (a cluster bootstrap). Each replicate draws as many participants as the
/// data has, uniformly with replacement (DrawParticipants, replicate after replicate, from the
/// seed), the same draws for every group, and sums their matrices; a group's rate
/// and T are then those of its summed matrix. Replicates in which a group has no trial are
/// left out of that group's interval. One interval per group; null for a group with trials of
/// fewer than 2 participants (`participants_in_group`).
struct ParticipantBootstrapResult {
  std::vector<BootstrapIntervals> intervals;
  std::vector<std::size_t> participants_in_group;
};
ParticipantBootstrapResult ParticipantBootstrap(const ClusteredCounts& data,
                                                const BootstrapOptions& options);

}  // namespace plavis::analysis
