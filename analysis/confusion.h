#pragma once
// Confusion matrices: counts of responses per stimulus, and their labelled-TSV form.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace plavis::analysis {

/// Counts of responses per stimulus. Inside plavis rows are stimuli and columns are responses
/// (docs/ANALYSIS.md); the thesis prints the transpose (table 5.3), see Orientation. The matrix may
/// be rectangular: responses outside the stimulus set are allowed.
struct ConfusionMatrix {
  std::vector<std::string> stimuli;    ///< row labels
  std::vector<std::string> responses;  ///< column labels
  Eigen::MatrixXd counts;              ///< stimuli.size() × responses.size(), non-negative

  /// Empty matrix over the given labels.
  static ConfusionMatrix Zero(std::vector<std::string> stimuli, std::vector<std::string> responses);
  /// Column index of a response label, or -1.
  int ResponseIndex(std::string_view label) const;
  /// Row index of a stimulus label, or -1.
  int StimulusIndex(std::string_view label) const;
  /// Total count N (eq. 5.1).
  double Total() const { return counts.sum(); }
};

/// How a count table is laid out on disk.
enum class Orientation {
  kStimuliAsRows,     ///< rows = stimulus, columns = response (plavis's own)
  kStimuliAsColumns,  ///< rows = response, columns = stimulus (the thesis's table 5.3)
};

/// "rows" → kStimuliAsRows, "columns" → kStimuliAsColumns; throws InputError naming `option`.
Orientation ParseOrientation(std::string_view text, std::string_view option);

/// Reads a labelled count table: '#' comment lines, then a header whose first cell is a corner
/// label (ignored) followed by column labels, then one row per label with non-negative numbers.
/// Throws InputError naming the file, line and column of any malformed cell, duplicate label or
/// ragged row.
ConfusionMatrix ReadCountTable(const std::string& path, Orientation orientation);
/// Same, from text already in memory (`name` is used in messages).
ConfusionMatrix ParseCountTable(std::string_view text, std::string_view name,
                                Orientation orientation);

/// Writes the matrix as a labelled TSV in the given orientation (integers written without a
/// decimal point). The corner cell is "stimulus\response" or "response\stimulus".
std::string FormatCountTable(const ConfusionMatrix& matrix, Orientation orientation);

/// A square labelled table of numbers (e.g. a dissimilarity matrix): rows and columns must carry
/// the same labels in the same order. Throws InputError otherwise.
struct LabelledSquare {
  std::vector<std::string> labels;
  Eigen::MatrixXd values;
};
LabelledSquare ReadSquareTable(const std::string& path);
LabelledSquare ParseSquareTable(std::string_view text, std::string_view name);

}  // namespace plavis::analysis
