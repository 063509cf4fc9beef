#pragma once
// The sections of summary.json computed from per-participant data and paired trials (internal
// to summary.cc): per-participant rates, the ANOVA and its pairwise t-tests, per-participant
// Sumby-Pollack, McNemar's tests, the McGurk table.

#include <string>
#include <vector>

#include "analysis/participants.h"
#include "analysis/response_log.h"
#include "core/json.h"

namespace plavis::analysis::summary_detail {

/// A Measured as JSON (null when undefined).
core::Json Value(const Measured& m);

/// participant_rates: one column per variable, one element per participant × condition × SNR
/// of the selection.
core::Json ParticipantRatesJson(const LogCube& cube, const std::vector<ParticipantRate>& rates);

/// anova: the repeated-measures ANOVA of the participants' identification rates (%) over
/// condition × SNR, and the paired t-tests between conditions at each SNR (Holm per SNR).
core::Json AnovaJson(const LogCube& cube, const std::vector<ParticipantRate>& rates);

/// sumby_pollack.by_participant: R_vc per participant and audiovisual condition.
core::Json SumbyPollackByParticipant(const LogCube& cube, const SharedLabels& labels,
                                     const std::string& audio_only);

/// mcnemar: every two conditions, pooled over SNRs (one Holm family) and at each SNR (one
/// family per SNR), on the selection's paired trials.
core::Json McNemarSectionJson(const LogCube& cube);

/// mcgurk: the McGurk table (tables 5.5-5.7).
core::Json McGurkJson(const LogCube& cube);

/// mcgurk_mcnemar: every two conditions for each incongruent stimulus at each SNR (success =
/// the audio consonant), Holm within each stimulus and SNR.
core::Json McGurkMcNemarJson(const LogCube& cube);

}  // namespace plavis::analysis::summary_detail
