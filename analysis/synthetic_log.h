#pragma once
// A synthetic response log with the design of the thesis's experiment I or II, for tests,
// benchmarks and the demo before real participants exist. Every participant id starts with "sim-"
// so that simulated data can never pass for real data. (The experiment module's virtual
// participants, which answer through the server, are the full simulation; this is the analysis's
// own.)

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "analysis/confusion.h"
#include "core/random.h"

namespace plavis::analysis {

struct SyntheticLogOptions {
  int participants = 17;  ///< thesis experiment I: 17 participants
  std::vector<std::string> vowels = {"a", "i", "u"};
  std::vector<double> snrs_db = {-24, -18, -12, -6, 0, 6};
  int practice_trials = 4;  ///< familiarisation trials per session
  int repeats = 1;          ///< each participant runs the sessions this many times
  /// One session mixing every condition (experiment II, thesis 5.5.1) instead of one session
  /// per condition in order (experiment I).
  bool mixed_session = false;
  std::uint64_t seed = core::kDefaultSeed;
  /// Throws core::InputError naming the field at fault and what is expected.
  void Check() const;
};

/// The design of the synthetic log of one of the thesis's experiments: its conditions in
/// session order, the table 5.3 condition (nil, natural or plf) whose confusions each one's
/// errors are drawn from, and the options with the experiment's SNRs and sessions.
struct SyntheticExperiment {
  std::vector<std::string> conditions;
  std::vector<std::string> error_tables;  ///< one per condition
  SyntheticLogOptions options;
};

/// Experiment I: nil, natural and plf, each with its own errors, one session each, at the SNRs
/// of `options`. Experiment II (thesis 5.5.1): the trackers' movements and the ground truth,
/// all as point-light faces (ground_truth, tex_lin, tex_cst, la_lin, their errors drawn from
/// the plf table), at -24, -18 and 0 dB in one mixed session. Throws InputError naming
/// --experiment for any other number.
SyntheticExperiment SyntheticExperimentDesign(int experiment, const SyntheticLogOptions& options);

/// Writes a tidy log (kLogColumns) for the conditions of `condition_order` (their confusion
/// patterns in `error_patterns`): one session per condition in that order, or one session
/// mixing them (`mixed_session`), each shuffled and preceded by `practice_trials` practice
/// trials (the session's last stimuli). Model, per condition c: the probability of a
/// correct answer at SNR s is g + (1 - g - l)/(1 + exp(-(s - s50_c)/w_c + u_p)) with guess
/// g = 0.1, lapse l = 0.03, w = 6 dB, s50 = -6 dB (nil), -30 dB (natural), -21 dB (others) and
/// a participant offset u_p ~ N(0, 0.5²); a wrong answer is drawn from the off-diagonal of
/// the condition's confusion pattern row. Each session also holds one McGurk stimulus (audio
/// b, video g, vowel a) per SNR (in nil its audio alone; video_consonant still names the
/// design's video token), answered b with the nil probability times 1 - v_c, the visual
/// weight v = 0 (nil), 0.8 (natural), 0.4 (others), else d (60 %) or g. Returns the number of
/// rows written.
std::int64_t WriteSyntheticLog(std::ostream& out, const std::vector<std::string>& condition_order,
                               const std::map<std::string, ConfusionMatrix>& error_patterns,
                               const SyntheticLogOptions& options);

}  // namespace plavis::analysis
