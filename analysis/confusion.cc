#include "analysis/confusion.h"

#include <cmath>
#include <string>
#include <unordered_set>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {

ConfusionMatrix ConfusionMatrix::Zero(std::vector<std::string> stimuli,
                                      std::vector<std::string> responses) {
  ConfusionMatrix m;
  m.counts = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(stimuli.size()),
                                   static_cast<Eigen::Index>(responses.size()));
  m.stimuli = std::move(stimuli);
  m.responses = std::move(responses);
  return m;
}

int ConfusionMatrix::ResponseIndex(std::string_view label) const {
  for (std::size_t j = 0; j < responses.size(); ++j) {
    if (responses[j] == label) return static_cast<int>(j);
  }
  return -1;
}

int ConfusionMatrix::StimulusIndex(std::string_view label) const {
  for (std::size_t i = 0; i < stimuli.size(); ++i) {
    if (stimuli[i] == label) return static_cast<int>(i);
  }
  return -1;
}

Orientation ParseOrientation(std::string_view text, std::string_view option) {
  if (text == "rows") return Orientation::kStimuliAsRows;
  if (text == "columns") return Orientation::kStimuliAsColumns;
  throw core::InputError(std::string(option) + ": expected 'rows' or 'columns', got '" +
                         std::string(text) + "'");
}

namespace {

/// A labelled numeric table as written: header labels, row labels, values (rows as on disk).
struct RawTable {
  std::vector<std::string> column_labels;
  std::vector<std::string> row_labels;
  Eigen::MatrixXd values;
};

void CheckUnique(const std::vector<std::string>& labels, std::string_view name, std::int64_t line,
                 const char* what) {
  std::unordered_set<std::string> seen;
  for (const auto& label : labels) {
    if (label.empty()) core::ThrowInput(name, line, {}, std::string("empty ") + what + " label");
    if (!seen.insert(label).second) {
      core::ThrowInput(name, line, {}, std::string("duplicate ") + what + " label '" + label + "'");
    }
  }
}

RawTable ParseRaw(std::string_view text, std::string_view name, bool require_non_negative) {
  RawTable table;
  std::vector<std::vector<double>> rows;
  std::int64_t line_number = 0;
  std::int64_t header_line = 0;
  std::vector<std::int64_t> row_lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (core::Trim(line).empty() || line.front() == '#') {
      if (end == text.size()) break;
      continue;
    }
    const auto fields = core::Split(line, '\t');
    if (table.column_labels.empty() && header_line == 0) {
      header_line = line_number;
      if (fields.size() < 2) {
        core::ThrowInput(
            name, line_number, {},
            "header must hold a corner cell and at least one label, separated by tabs");
      }
      for (std::size_t j = 1; j < fields.size(); ++j) {
        table.column_labels.emplace_back(core::Trim(fields[j]));
      }
      CheckUnique(table.column_labels, name, line_number, "column");
    } else {
      if (fields.size() != table.column_labels.size() + 1) {
        core::ThrowInput(name, line_number, {},
                         "expected " + std::to_string(table.column_labels.size() + 1) +
                             " tab-separated cells (a label and " +
                             std::to_string(table.column_labels.size()) + " values), got " +
                             std::to_string(fields.size()));
      }
      table.row_labels.emplace_back(core::Trim(fields[0]));
      std::vector<double> row;
      for (std::size_t j = 1; j < fields.size(); ++j) {
        const std::string_view cell = core::Trim(fields[j]);
        const auto value = cell.empty() ? std::optional<double>(0.0) : core::ParseDouble(cell);
        if (!value || (require_non_negative && *value < 0)) {
          core::ThrowInput(name, line_number, table.column_labels[j - 1],
                           std::string("expected a ") +
                               (require_non_negative ? "non-negative count" : "number") +
                               ", got '" + std::string(cell) + "'");
        }
        row.push_back(*value);
      }
      rows.push_back(std::move(row));
      row_lines.push_back(line_number);
    }
    if (end == text.size()) break;
  }
  if (table.column_labels.empty()) core::ThrowInput(name, 0, {}, "no header line (empty table)");
  if (rows.empty()) core::ThrowInput(name, 0, {}, "no data rows after the header");
  CheckUnique(table.row_labels, name, row_lines.back(), "row");
  table.values.resize(static_cast<Eigen::Index>(rows.size()),
                      static_cast<Eigen::Index>(table.column_labels.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < rows[i].size(); ++j) table.values(i, j) = rows[i][j];
  }
  return table;
}

std::string FormatCell(double value) {
  if (value == std::floor(value) && std::abs(value) < 1e15) {
    return std::to_string(static_cast<long long>(value));
  }
  return core::FormatNumber(value);
}

}  // namespace

ConfusionMatrix ParseCountTable(std::string_view text, std::string_view name,
                                Orientation orientation) {
  RawTable raw = ParseRaw(text, name, /*require_non_negative=*/true);
  ConfusionMatrix m;
  if (orientation == Orientation::kStimuliAsRows) {
    m.stimuli = std::move(raw.row_labels);
    m.responses = std::move(raw.column_labels);
    m.counts = std::move(raw.values);
  } else {
    m.stimuli = std::move(raw.column_labels);
    m.responses = std::move(raw.row_labels);
    m.counts = raw.values.transpose();
  }
  return m;
}

ConfusionMatrix ReadCountTable(const std::string& path, Orientation orientation) {
  return ParseCountTable(core::ReadFile(path), path, orientation);
}

std::string FormatCountTable(const ConfusionMatrix& matrix, Orientation orientation) {
  const bool rows_are_stimuli = orientation == Orientation::kStimuliAsRows;
  const auto& row_labels = rows_are_stimuli ? matrix.stimuli : matrix.responses;
  const auto& column_labels = rows_are_stimuli ? matrix.responses : matrix.stimuli;
  std::string out = rows_are_stimuli ? "stimulus\\response" : "response\\stimulus";
  for (const auto& label : column_labels) out += "\t" + label;
  out += "\n";
  for (std::size_t i = 0; i < row_labels.size(); ++i) {
    out += row_labels[i];
    for (std::size_t j = 0; j < column_labels.size(); ++j) {
      const double v = rows_are_stimuli ? matrix.counts(i, j) : matrix.counts(j, i);
      out += "\t" + FormatCell(v);
    }
    out += "\n";
  }
  return out;
}

LabelledSquare ParseSquareTable(std::string_view text, std::string_view name) {
  RawTable raw = ParseRaw(text, name, /*require_non_negative=*/false);
  if (raw.row_labels != raw.column_labels) {
    throw core::InputError(std::string(name) +
                           ": a square table needs the same labels, in the same order, on its "
                           "rows and its header (got " +
                           std::to_string(raw.row_labels.size()) + " rows and " +
                           std::to_string(raw.column_labels.size()) + " columns)");
  }
  return {std::move(raw.row_labels), std::move(raw.values)};
}

LabelledSquare ReadSquareTable(const std::string& path) {
  return ParseSquareTable(core::ReadFile(path), path);
}

}  // namespace plavis::analysis
