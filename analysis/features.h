#pragma once
// The phoneme inventory with its phonetic features, and the relative transmitted information
// per feature (Miller & Nicely 1955; thesis 5.4.2.3).

#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "analysis/confusion.h"
#include "analysis/measures.h"

namespace plavis::analysis {

/// A phoneme inventory: labels (SAMPA) in a fixed order, and for each feature the class of each
/// label. Read from a TSV whose first column is `label`; columns named `ipa` and `description`
/// are informative; every other column is a feature (corpora/data/consonants-fr.tsv).
class FeatureTable {
 public:
  /// Parses the table; throws InputError naming the file and line of a duplicate or empty
  /// label, a ragged row, or an empty feature value.
  static FeatureTable Parse(std::string_view text, std::string_view name);
  static FeatureTable Read(const std::string& path);

  const std::vector<std::string>& labels() const { return labels_; }
  const std::vector<std::string>& features() const { return features_; }
  bool Contains(std::string_view label) const { return index_.count(std::string(label)) > 0; }
  /// Position of the label in the inventory, or -1.
  int IndexOf(std::string_view label) const;
  /// Class of `label` for `feature`; throws InputError if either is unknown.
  const std::string& ClassOf(std::string_view label, std::string_view feature) const;
  /// The name the table was read from (for messages).
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::vector<std::string> labels_;
  std::vector<std::string> features_;
  std::unordered_map<std::string, int> index_;
  std::vector<std::vector<std::string>> classes_;  // [label][feature]
};

/// The matrix collapsed over the classes of `feature`: stimuli and responses replaced by their
/// classes (labels in order of first appearance in the inventory), counts summed.
ConfusionMatrix CollapseByFeature(const ConfusionMatrix& matrix, const FeatureTable& table,
                                  std::string_view feature);

/// Measures of the collapsed matrix for one feature (its T is the feature's relative
/// transmitted information).
struct FeatureTransmission {
  std::string feature;
  std::vector<std::string> classes;
  MatrixMeasures measures;
};

/// One entry per feature of the table, in the table's order.
std::vector<FeatureTransmission> TransmissionByFeature(const ConfusionMatrix& matrix,
                                                       const FeatureTable& table);

/// Sumby-Pollack relative visual contribution R_vc = (T_AV - T_A) / (1 - T_A) from relative
/// transmitted information (eq. 5.9). Null with a reason when either T is null or T_A = 1.
Measured SumbyPollack(const Measured& t_audiovisual, const Measured& t_audio);

}  // namespace plavis::analysis
