#include "analysis/features.h"

#include <unordered_set>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {

FeatureTable FeatureTable::Parse(std::string_view text, std::string_view name) {
  FeatureTable table;
  table.name_ = std::string(name);
  std::vector<int> feature_columns;
  std::size_t header_size = 0;
  std::int64_t line_number = 0;
  for (std::string_view line : core::Split(text, '\n')) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (core::Trim(line).empty() || line.front() == '#') continue;
    const auto fields = core::Split(line, '\t');
    if (header_size == 0) {
      if (core::Trim(fields[0]) != "label") {
        core::ThrowInput(
            name, line_number, {},
            "the header's first column must be 'label', got '" + std::string(fields[0]) + "'");
      }
      header_size = fields.size();
      for (std::size_t j = 1; j < fields.size(); ++j) {
        const std::string_view column = core::Trim(fields[j]);
        if (column == "ipa" || column == "description") continue;
        if (column.empty())
          core::ThrowInput(name, line_number, {}, "empty column name in the header");
        feature_columns.push_back(static_cast<int>(j));
        table.features_.emplace_back(column);
      }
      continue;
    }
    if (fields.size() != header_size) {
      core::ThrowInput(name, line_number, {},
                       "expected " + std::to_string(header_size) + " tab-separated cells, got " +
                           std::to_string(fields.size()));
    }
    const std::string label(core::Trim(fields[0]));
    if (label.empty()) core::ThrowInput(name, line_number, "label", "empty label");
    if (!table.index_.emplace(label, static_cast<int>(table.labels_.size())).second) {
      core::ThrowInput(name, line_number, "label", "duplicate label '" + label + "'");
    }
    table.labels_.push_back(label);
    std::vector<std::string> classes;
    for (std::size_t f = 0; f < feature_columns.size(); ++f) {
      const std::string_view value = core::Trim(fields[feature_columns[f]]);
      if (value.empty()) {
        core::ThrowInput(name, line_number, table.features_[f],
                         "empty feature value for '" + label + "'");
      }
      classes.emplace_back(value);
    }
    table.classes_.push_back(std::move(classes));
  }
  if (table.labels_.empty())
    core::ThrowInput(name, 0, {}, "no labels (expected a header and rows)");
  return table;
}

FeatureTable FeatureTable::Read(const std::string& path) {
  return Parse(core::ReadFile(path), path);
}

int FeatureTable::IndexOf(std::string_view label) const {
  const auto it = index_.find(std::string(label));
  return it == index_.end() ? -1 : it->second;
}

const std::string& FeatureTable::ClassOf(std::string_view label, std::string_view feature) const {
  const int i = IndexOf(label);
  if (i < 0) {
    throw core::InputError(name_ + ": unknown label '" + std::string(label) + "'");
  }
  for (std::size_t f = 0; f < features_.size(); ++f) {
    if (features_[f] == feature) return classes_[i][f];
  }
  throw core::InputError(name_ + ": unknown feature '" + std::string(feature) + "'");
}

ConfusionMatrix CollapseByFeature(const ConfusionMatrix& matrix, const FeatureTable& table,
                                  std::string_view feature) {
  // Classes in inventory order, restricted to those the matrix uses.
  std::vector<std::string> classes;
  std::unordered_set<std::string> used;
  for (const auto& label : matrix.stimuli) used.insert(table.ClassOf(label, feature));
  for (const auto& label : matrix.responses) used.insert(table.ClassOf(label, feature));
  for (const auto& label : table.labels()) {
    const std::string& c = table.ClassOf(label, feature);
    if (used.count(c) > 0 && std::find(classes.begin(), classes.end(), c) == classes.end()) {
      classes.push_back(c);
    }
  }
  ConfusionMatrix out = ConfusionMatrix::Zero(classes, classes);
  const auto class_index = [&](const std::string& label) {
    return static_cast<int>(
        std::find(classes.begin(), classes.end(), table.ClassOf(label, feature)) - classes.begin());
  };
  std::vector<int> row_class(matrix.stimuli.size()), column_class(matrix.responses.size());
  for (std::size_t i = 0; i < matrix.stimuli.size(); ++i)
    row_class[i] = class_index(matrix.stimuli[i]);
  for (std::size_t j = 0; j < matrix.responses.size(); ++j)
    column_class[j] = class_index(matrix.responses[j]);
  for (Eigen::Index i = 0; i < matrix.counts.rows(); ++i) {
    for (Eigen::Index j = 0; j < matrix.counts.cols(); ++j) {
      out.counts(row_class[i], column_class[j]) += matrix.counts(i, j);
    }
  }
  return out;
}

std::vector<FeatureTransmission> TransmissionByFeature(const ConfusionMatrix& matrix,
                                                       const FeatureTable& table) {
  std::vector<FeatureTransmission> out;
  for (const auto& feature : table.features()) {
    ConfusionMatrix collapsed = CollapseByFeature(matrix, table, feature);
    MatrixMeasures measures = ComputeMeasures(collapsed);
    if (!measures.T.has_value() && measures.n > 0) {
      measures.T.reason =
          "every stimulus has the same " + feature + " (one class): nothing to transmit";
    }
    out.push_back({feature, collapsed.stimuli, std::move(measures)});
  }
  return out;
}

Measured SumbyPollack(const Measured& t_audiovisual, const Measured& t_audio) {
  if (!t_audiovisual.has_value()) return Measured::Null("T_AV is null: " + t_audiovisual.reason);
  if (!t_audio.has_value()) return Measured::Null("T_A is null: " + t_audio.reason);
  const double ta = *t_audio.value;
  if (ta >= 1.0) {
    return Measured::Null("T_A = 1: audio alone transmits everything, no room for a visual gain");
  }
  return Measured::Of((*t_audiovisual.value - ta) / (1.0 - ta));  // eq. 5.9
}

}  // namespace plavis::analysis
