#pragma once
// Paired comparison of two visual conditions on the same participants and stimuli: the 2 × 2
// tables of McNemar's test (thesis 5.4.2.6, footnote 62).
//
// A pair is two trials of the same participant, vowel, audio consonant, video consonant and
// SNR, one in each condition (other columns, such as session or block, may differ). When a
// participant saw that stimulus several times in a condition, the k-th presentation in A is
// paired with the k-th in B, in the order of the log; presentations without a partner (a
// missing trial, or more repetitions in one condition than in the other) are left out of the
// table and counted as unpaired.

#include <string>
#include <vector>

#include "analysis/response_log.h"
#include "analysis/stat_tests.h"

namespace plavis::analysis {

/// Which trials are paired, and what counts as a success.
enum class PairedTrials {
  kSelection,  ///< the cube's selection; success = the response is the stimulus label
  kMcGurk,     ///< incongruent trials only; success = the response is the audio consonant
};

struct PairingOptions {
  PairedTrials trials = PairedTrials::kSelection;
  /// Columns that split the pairs into separate tables: any of participant, snr_db, vowel,
  /// audio_consonant, video_consonant (the columns both trials of a pair share).
  std::vector<std::string> by;
  /// Throws InputError naming `option` for a column that is not one of those.
  void Check(const std::string& option) const;
};

/// The paired outcomes (rows: condition A correct / wrong; columns: condition B correct /
/// wrong): a = both correct, b = only A, c = only B, d = neither.
struct PairedTable {
  double a = 0, b = 0, c = 0, d = 0;
  double unpaired_a = 0, unpaired_b = 0;  ///< presentations without a partner
  double pairs() const { return a + b + c + d; }
};

struct PairedComparison {
  std::vector<std::string> values;  ///< one per `by` column (as written in the log)
  PairedTable table;
  McNemarResult test;  ///< McNemar(b, c)
};

/// The tables of conditions `a` and `b` per combination of the `by` values that has at least
/// one presentation in either condition, in the order of those values (participants in order
/// of appearance, SNRs ascending, labels in inventory order). Throws InputError naming the
/// condition when the cube has no such condition, or when a and b are the same.
std::vector<PairedComparison> PairConditions(const LogCube& cube, const std::string& a,
                                             const std::string& b, const PairingOptions& options);

}  // namespace plavis::analysis
