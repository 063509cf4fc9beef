#include "analysis/log_rows.h"

#include <algorithm>
#include <optional>

#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {
namespace {

/// Finds the first line where (participant, session, trial) occurs, for the duplicate message.
std::int64_t FirstLineOf(const std::string& path, int p_col, int s_col, int t_col,
                         std::string_view participant, std::string_view session,
                         std::string_view trial, core::Delimiter delimiter) {
  core::LineReader reader(path);
  core::FieldSplitter splitter(delimiter);
  std::vector<std::string_view> fields;
  std::string_view line;
  reader.Next(line);  // header
  while (reader.Next(line)) {
    if (!splitter.Split(line, fields, nullptr)) continue;
    const int need = std::max({p_col, s_col, t_col});
    if (static_cast<int>(fields.size()) <= need) continue;
    if (fields[p_col] == participant && fields[s_col] == session && fields[t_col] == trial) {
      return reader.line_number();
    }
  }
  return 0;
}

}  // namespace

LabelTable::LabelTable(const std::vector<std::string>& labels) : short_labels_(1 << 16, -1) {
  for (std::size_t i = 0; i < labels.size(); ++i)
    label_ids_.emplace(labels[i], static_cast<int>(i));
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string& l = labels[i];
    if (l.size() == 1)
      short_labels_[static_cast<unsigned char>(l[0])] = static_cast<std::int16_t>(i);
    if (l.size() == 2) {
      short_labels_[static_cast<unsigned char>(l[0]) | (static_cast<unsigned char>(l[1]) << 8)] =
          static_cast<std::int16_t>(i);
    }
  }
}

RowParser::RowParser(const LogHeader& header, const std::vector<std::string>& key_columns,
                     const std::vector<std::string>& labels, const std::string& inventory_name,
                     const std::string& source, const std::string& path, core::Delimiter delimiter,
                     bool include_practice)
    : header_(header),
      snr_key_(-1),
      labels_(labels),
      inventory_name_(inventory_name),
      source_(source),
      path_(path),
      delimiter_(delimiter),
      include_practice_(include_practice),
      key_interners_(key_columns.size()),
      key_(key_columns.size()) {
  for (std::size_t k = 0; k < key_columns.size(); ++k) {
    key_fields_.push_back(header.Column(key_columns[k]));
    if (key_columns[k] == "snr_db") snr_key_ = static_cast<int>(k);
  }
}

void RowParser::BadPractice(std::string_view value, std::int64_t line) const {
  core::ThrowInput(source_, line, "practice",
                   "expected 0, 1, true or false, got '" + std::string(value) + "'");
}

void RowParser::BadSnr(std::string_view value, std::int64_t line) const {
  core::ThrowInput(source_, line, "snr_db",
                   "expected a number of dB, got '" + std::string(value) + "'");
}

void RowParser::BadTrial(std::string_view value, std::int64_t line) const {
  core::ThrowInput(source_, line, "trial",
                   "expected a non-negative integer, got '" + std::string(value) + "'");
}

void RowParser::Duplicate(const std::vector<std::string_view>& fields, std::int64_t line) const {
  const int p = header_.participant, s = header_.session, t = header_.trial;
  // The first occurrence is found by a second pass over the file (not for stdin).
  const std::int64_t first =
      path_ == "-" ? 0 : FirstLineOf(path_, p, s, t, fields[p], fields[s], fields[t], delimiter_);
  core::ThrowInput(source_, line, {},
                   "duplicate trial: participant '" + std::string(fields[p]) + "', session '" +
                       std::string(fields[s]) + "', trial " + std::string(fields[t]) +
                       " already appears " +
                       (first > 0 ? "on line " + std::to_string(first) : "earlier"));
}

void RowParser::UnknownLabel(std::string_view value, int column, std::int64_t line) const {
  core::ThrowInput(
      source_, line, header_.names[column],
      "unknown label '" + std::string(value) + "' (not in the inventory " + inventory_name_ + ")");
}

void RowParser::BadResponseTime(std::string_view value, std::int64_t line) const {
  core::ThrowInput(source_, line, "rt_ms",
                   "expected a number of milliseconds, got '" + std::string(value) + "'");
}

}  // namespace plavis::analysis
