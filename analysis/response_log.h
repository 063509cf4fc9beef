#pragma once
// Reading tidy response logs (ARCHITECTURE.md: one row per trial) into an aggregated "cube":
// counts per distinct combination of key columns, stimulus and response. Streaming: memory
// grows with the number of distinct combinations and participant-sessions, never with rows.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "analysis/confusion.h"
#include "analysis/features.h"
#include "analysis/participant_trials.h"

namespace plavis::analysis {

/// The columns of the tidy log, in the order plavis writes them (experiment export).
extern const std::vector<std::string> kLogColumns;
/// Columns a log must have; the others are optional.
extern const std::vector<std::string> kRequiredLogColumns;
/// The key columns every cube keeps, those of them the log has (condition always: it is
/// required): condition, snr_db, vowel. LogOptions::extra_keys come after them.
extern const std::vector<std::string> kBuiltInKeyColumns;

/// Which consonant is "the stimulus" of a trial (they differ only for McGurk trials).
enum class StimulusSide { kAudio, kVideo };

/// Which trials an analysis counts. One selection per cube, so that every section of one
/// summary is computed from the same trials (the McGurk table excepted: it is made of the
/// incongruent trials and their congruent references by definition).
struct TrialSelection {
  StimulusSide stimulus = StimulusSide::kAudio;
  bool include_incongruent = false;  ///< McGurk trials are analysed apart by default
  bool include_practice = false;     ///< practice (familiarisation) trials are left out
};

struct LogOptions {
  /// Key columns kept in the cube in addition to kBuiltInKeyColumns (any column of the log,
  /// e.g. participant, session, block; the built-in ones may be listed too). Each one
  /// multiplies the cube's size.
  std::vector<std::string> extra_keys;
  TrialSelection selection;
  bool quiet = false;  ///< no progress bar on stderr
};

/// What the reader saw.
struct LogStats {
  std::int64_t rows = 0;              ///< data rows read
  std::int64_t practice_skipped = 0;  ///< practice rows left out
  std::int64_t trials = 0;            ///< rows kept
  std::int64_t incongruent = 0;       ///< kept rows whose video consonant ≠ audio consonant
  std::int64_t participant_sessions = 0;
};

/// The aggregated log.
struct LogCube {
  std::string source;                                ///< file name, for messages
  std::vector<std::string> key_columns;              ///< condition, snr_db, vowel, extras
  std::vector<std::vector<std::string>> key_values;  ///< distinct values per key column, in order
  std::vector<std::string> labels;                   ///< phoneme labels, inventory order
  struct Cell {
    std::vector<std::uint32_t> key;  ///< index into key_values per key column
    int audio = -1;                  ///< index into labels
    int video = -1;                  ///< index into labels, -1 when the trial had no video label
    int response = -1;               ///< index into labels
    double count = 0;
    double rt_sum_ms = 0;  ///< sum of rt_ms over the trials that had one
    double rt_count = 0;
  };
  std::vector<Cell> cells;
  LogStats stats;
  TrialSelection selection;  ///< the trials every derived matrix counts
  /// Every kept row again, per participant and stimulus, in log order (the McGurk trials too;
  /// the selection applies when they are counted). Slot key ids index key_values.
  ParticipantTrials trials;

  /// Index of a key column, or -1.
  int KeyIndex(const std::string& column) const;
  bool Congruent(const Cell& c) const { return c.video < 0 || c.video == c.audio; }
  /// Whether a kept trial with these labels is in the selection.
  bool Selected(int audio, int video) const {
    return selection.include_incongruent || video < 0 || video == audio;
  }
  /// The stimulus label of a trial under the selection.
  int StimulusOf(int audio, int video) const {
    return selection.stimulus == StimulusSide::kVideo && video >= 0 ? video : audio;
  }
};

/// Reads a TSV (or .csv) log. Throws InputError naming file, line and column for: a missing
/// required column, a row with the wrong number of fields, an empty participant/session, a
/// non-integer trial, a label not in the feature table, a non-numeric snr_db or rt_ms, a
/// practice flag other than 0/1/true/false, and a duplicate trial (same participant, session
/// and trial twice, with the line of its first occurrence). Values of snr_db are ordered
/// numerically; conditions with the thesis's names first, in its order (nil, natural, plf,
/// ground_truth, tex_lin, tex_cst, la_lin, la_cst), then the others in order of first
/// appearance; other key values in order of first appearance.
LogCube ReadResponseLog(const std::string& path, const FeatureTable& inventory,
                        const LogOptions& options);

/// One group of trials and its confusion matrix.
struct Group {
  std::vector<std::string> values;  ///< one value per grouping column
  ConfusionMatrix matrix;
  double rt_mean_ms_sum = 0, rt_count = 0;
  /// The combination's mixed-radix code over the grouping columns' value indices (the last
  /// column fastest): groups are listed by ascending code.
  std::uint64_t code = 0;
  double total() const { return matrix.Total(); }
};

/// Confusion matrices of the cube's selection grouped by `columns` (key columns of the cube).
/// Every combination of the observed values is returned, in order, including empty ones
/// (Total() = 0 → "no trials"). All matrices share the labels of SharedLabels. Throws
/// InputError for a column that is not a key column of the cube.
std::vector<Group> GroupMatrices(const LogCube& cube, const std::vector<std::string>& columns);

/// The labels every matrix of a cube shares: the stimuli of the selection seen anywhere in the
/// log, and the responses seen anywhere plus the stimuli, in inventory order; with, for each
/// label of the cube, its row (-1 if not a stimulus) and its column.
struct SharedLabels {
  std::vector<std::string> stimuli, responses;
  std::vector<int> row_of, column_of;
};
SharedLabels SharedLabelsOf(const LogCube& cube);

/// Incongruent (McGurk) trials of one condition, audio/video pair, vowel and SNR.
struct McGurkRow {
  std::string condition, vowel, audio, video, snr_db;
  double n = 0;
  double audio_answers = 0;             ///< responses equal to the audio consonant
  double video_answers = 0;             ///< responses equal to the video consonant
  std::vector<double> response_counts;  ///< per label of the cube
};

/// The McGurk table (thesis tables 5.5-5.6): one row per incongruent (condition, vowel, audio,
/// video) and SNR, plus reference rows for the congruent tokens of the same vowel and
/// consonants (video = audio) in every condition, so that the percentages can be compared.
std::vector<McGurkRow> McGurkTable(const LogCube& cube);

}  // namespace plavis::analysis
