#pragma once
// The whole analysis of a response log or of a set of count tables, as one JSON document
// (summary.json): the machine-readable result that scripts read and that the HTML report is
// drawn from.

#include <map>
#include <string>
#include <vector>

#include "analysis/confusion.h"
#include "analysis/features.h"
#include "analysis/hclust.h"
#include "analysis/measures.h"
#include "analysis/response_log.h"
#include "core/json.h"

namespace plavis::analysis {

struct SummaryOptions {
  /// Grouping of the per-group table and confusion TSVs (thesis table 5.2: condition × SNR).
  std::vector<std::string> by = {"condition", "snr_db"};
  /// The audio-only condition, reference of Sumby-Pollack's R_vc (eq. 5.9).
  std::string audio_only = "nil";
  /// Confusion trees (5.4.2.5): single linkage of D = 1 - S / max S, cut at 0.5 (the thesis's
  /// example of figure 5.5).
  Linkage tree_linkage = Linkage::kSingle;
  double cut_height = 0.5;
  BootstrapOptions bootstrap;
  /// Participants as the resampling unit of the intervals (a cluster bootstrap); a log with a
  /// single participant falls back to its trials (and summary.json says so). Count tables
  /// always resample trials.
  BootstrapUnit bootstrap_unit = BootstrapUnit::kParticipant;
  /// Throws core::InputError naming the option at fault (the bootstrap's included).
  void Check() const;
};

/// Measures of a matrix as JSON: the keys of `plavis analyze counts --json` (labels, n,
/// identification_rate, error_rate, H_s, H_r, H_M, H_error, I, T, error_dispersion), plus
/// I_miller_madow, T_miller_madow, stimulus_rate and null_reasons (key → why it is null).
core::Json MeasuresToJson(const MatrixMeasures& m);

/// Dendrogram as JSON {labels, merge, height, order} in R's hclust convention.
core::Json DendrogramToJson(const Dendrogram& tree);
/// The inverse of DendrogramToJson (for the report).
Dendrogram DendrogramFromJson(const core::Json& json);

/// Matrix as an array of rows.
core::Json MatrixToJson(const Eigen::MatrixXd& m);

/// Summary of a response log, every section from the cube's trial selection: per group of
/// `by`, per condition (with features, trees), per condition and SNR, the per-participant
/// identification rates, Sumby-Pollack pooled / per SNR / per participant, the
/// repeated-measures ANOVA of identification rates (condition × SNR) with Holm-adjusted paired
/// t-tests at each SNR, McNemar's tests between every two conditions (pooled and per SNR), and
/// the McGurk table with its McNemar tests. Throws InputError when the participant bootstrap
/// needs a grouping column the cube was read without a participant key for (see
/// ParticipantKeyNeeded).
core::Json SummarizeLog(const LogCube& cube, const FeatureTable& inventory,
                        const SummaryOptions& options);

/// Whether the reader must keep `participant` as a key column for SummarizeLog: with the
/// participant bootstrap, groups of `by` columns other than kBuiltInKeyColumns (condition,
/// snr_db, vowel) are resampled from the cube's per-participant cells.
bool ParticipantKeyNeeded(const SummaryOptions& options);

/// The grouping of `plavis analyze log` without --by: condition × SNR (thesis table 5.2), or
/// condition alone for a log without an snr_db column.
std::vector<std::string> DefaultGrouping(const LogCube& cube);

/// Summary of named count tables (e.g. the thesis's nil, natural, plf): measures, features,
/// trees, and pooled Sumby-Pollack against options.audio_only when present.
core::Json SummarizeTables(const std::vector<std::pair<std::string, ConfusionMatrix>>& tables,
                           const FeatureTable& inventory, const SummaryOptions& options);

}  // namespace plavis::analysis
