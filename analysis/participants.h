#pragma once
// What a log says about each participant, under the cube's trial selection: identification
// rates per condition and SNR (the ANOVA's data) and confusion matrices per condition
// (per-participant Sumby-Pollack).

#include <cstdint>
#include <functional>
#include <vector>

#include "analysis/bootstrap.h"
#include "analysis/confusion.h"
#include "analysis/response_log.h"

namespace plavis::analysis {

/// Trials and correct answers of one participant in one condition at one SNR.
struct ParticipantRate {
  std::uint32_t participant = 0;  ///< index into cube.trials
  std::uint32_t condition = 0;    ///< index into the cube's condition values
  std::uint32_t snr = 0;          ///< index into the cube's snr_db values (0 without snr_db)
  std::int64_t n = 0, correct = 0;
};

/// Every (participant, condition, SNR) with trials in the selection, ordered by participant,
/// condition, SNR (indices). A trial is correct when its response is its stimulus label (the
/// audio or video consonant, as the selection says).
std::vector<ParticipantRate> ParticipantRates(const LogCube& cube);

/// Calls `visit(p, matrices)` for every participant p in order, with one matrix per condition
/// of the cube (empty when p has no trial there) over `labels`, under the selection.
void ForEachParticipantMatrices(
    const LogCube& cube, const SharedLabels& labels,
    const std::function<void(std::uint32_t, const std::vector<ConfusionMatrix>&)>& visit);

/// The per-participant counts of the groups of several groupings (each one the result of
/// GroupMatrices over `columns[i]`), one grouping after the other, for the participant
/// bootstrap. Groupings of condition, snr_db and vowel come from cube.trials; any other column
/// needs `participant` among the cube's key columns (InputError otherwise). A grouping must
/// not contain participant itself.
ClusteredCounts ClusteredCountsOf(const LogCube& cube, const SharedLabels& labels,
                                  const std::vector<std::vector<std::string>>& columns,
                                  const std::vector<const std::vector<Group>*>& groups);

}  // namespace plavis::analysis
