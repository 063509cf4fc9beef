#pragma once
// The row parser of the response-log reader (internal to the reader, response_log.cc): one
// data row's fields checked and turned into key ids, participant, labels and response time,
// and the duplicate-trial check.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "analysis/log_cells.h"
#include "analysis/log_header.h"
#include "core/error.h"
#include "core/line_reader.h"
#include "core/text.h"

namespace plavis::analysis {

/// Label → index in the inventory's labels, through a direct table for labels of one or two
/// bytes (all of SAMPA's consonants) and a hash map for the others.
class LabelTable {
 public:
  explicit LabelTable(const std::vector<std::string>& labels);
  /// The index of `value`, or -1 when it is not a label.
  int Find(std::string_view value) const {
    if (value.size() == 1 || value.size() == 2) {
      const unsigned index = static_cast<unsigned char>(value[0]) |
                             (value.size() == 2 ? static_cast<unsigned char>(value[1]) << 8 : 0u);
      // A 1-byte label x and the 2-byte "x\0" cannot be confused: text has no NUL bytes.
      if (short_labels_[index] >= 0) return static_cast<int>(short_labels_[index]);
    }
    const auto it = label_ids_.find(value);
    return it == label_ids_.end() ? -1 : it->second;
  }

 private:
  std::unordered_map<std::string, int, StringHash, std::equal_to<>> label_ids_;
  std::vector<std::int16_t> short_labels_;
};

/// Trials seen per participant-session: one bit per trial number below kBitTrials, a hash set
/// for the larger ones (a trial number of 10^15 once asked for a bitset of petabytes: found by
/// tests/fuzz/log_summary), so that a session's bits take at most kBitTrials / 8 bytes. The
/// line where each was first seen is recomputed only when a duplicate is found (a second, rare
/// pass).
class TrialSet {
 public:
  static constexpr std::int64_t kBitTrials = std::int64_t{1} << 16;

  /// Returns false if (participant, session, trial) was already seen.
  bool Insert(std::uint32_t participant, std::uint32_t session, std::int64_t trial) {
    const std::uint64_t key = (static_cast<std::uint64_t>(participant) << 32) | session;
    if (trial >= kBitTrials) return large_[key].insert(trial).second;
    if (current_ == nullptr || key != current_key_) {
      current_ = &bits_[key];
      current_key_ = key;
    }
    const auto word = static_cast<std::size_t>(trial >> 6);
    if (word >= current_->size()) current_->resize(word + 1, 0);
    const std::uint64_t mask = std::uint64_t{1} << (trial & 63);
    if ((*current_)[word] & mask) return false;
    (*current_)[word] |= mask;
    return true;
  }
  std::size_t sessions() const {
    std::size_t n = bits_.size();
    for (const auto& [key, trials] : large_) n += bits_.count(key) ? 0 : 1;
    return n;
  }

 private:
  std::unordered_map<std::uint64_t, std::vector<std::uint64_t>> bits_;
  std::unordered_map<std::uint64_t, std::unordered_set<std::int64_t>> large_;
  std::vector<std::uint64_t>* current_ = nullptr;
  std::uint64_t current_key_ = 0;
};

/// One data row, parsed.
struct LogRow {
  std::uint32_t participant = 0;              ///< participant id (order of first appearance)
  int audio = -1, video = -1, response = -1;  ///< indices into the labels; video -1: none
  bool has_rt = false;
  double rt_ms = 0;
};

/// Checks and parses the data rows of one log, interning the key columns' values.
class RowParser {
 public:
  /// `key_columns`: the cube's (KeyColumnsOf). `path` and `delimiter` let the duplicate
  /// message find the first occurrence by reading the file again (not for stdin, "-").
  RowParser(const LogHeader& header, const std::vector<std::string>& key_columns,
            const std::vector<std::string>& labels, const std::string& inventory_name,
            const std::string& source, const std::string& path, core::Delimiter delimiter,
            bool include_practice);

  /// Parses the fields of data line `line` into `row` and key(). False for a practice row
  /// left out (nothing else is checked then). Throws InputError naming the file, line and
  /// column for a practice flag other than 0/1/true/false (or empty), an empty participant or
  /// session, a non-numeric snr_db, a trial that is not a non-negative integer, a duplicate
  /// (participant, session, trial), a label not in the inventory, a missing response, a
  /// non-numeric rt_ms; in that order.
  bool Parse(const std::vector<std::string_view>& fields, std::int64_t line, LogRow* row);

  /// The key ids of the last row parsed, one per key column (ids in order of first appearance).
  const std::vector<std::uint32_t>& key() const { return key_; }
  /// The distinct values of each key column, by id.
  const std::vector<Interner>& key_interners() const { return key_interners_; }
  const LogHeader& header() const { return header_; }
  /// Participant-sessions seen.
  std::size_t sessions() const { return trials_.sessions(); }

 private:
  bool IsPractice(std::string_view value, std::int64_t line) const;
  void CheckSnr(const std::vector<std::string_view>& fields, std::int64_t line);
  int LabelOf(std::string_view value, int column, std::int64_t line) const;
  double ResponseTime(std::string_view value, std::int64_t line) const;
  // The error paths, out of line.
  [[noreturn]] void BadPractice(std::string_view value, std::int64_t line) const;
  [[noreturn]] void BadSnr(std::string_view value, std::int64_t line) const;
  [[noreturn]] void BadTrial(std::string_view value, std::int64_t line) const;
  [[noreturn]] void Duplicate(const std::vector<std::string_view>& fields, std::int64_t line) const;
  [[noreturn]] void UnknownLabel(std::string_view value, int column, std::int64_t line) const;
  [[noreturn]] void BadResponseTime(std::string_view value, std::int64_t line) const;

  const LogHeader& header_;
  std::vector<int> key_fields_;
  int snr_key_;
  LabelTable labels_;
  std::string inventory_name_, source_, path_;
  core::Delimiter delimiter_;
  bool include_practice_;
  std::vector<Interner> key_interners_;
  Interner session_interner_, participant_interner_;
  std::vector<std::uint32_t> key_;
  std::vector<bool> snr_checked_;  // per interned snr value: numeric check done
  TrialSet trials_;
};

// The parser runs once per row: its checks are inline (in the reader's loop), their messages
// out of line (log_rows.cc).

inline bool RowParser::Parse(const std::vector<std::string_view>& fields, std::int64_t line,
                             LogRow* row) {
  const LogHeader& h = header_;
  if (h.practice >= 0 && IsPractice(fields[h.practice], line) && !include_practice_) return false;
  for (std::size_t k = 0; k < key_.size(); ++k) {
    key_[k] = key_interners_[k].Intern(fields[key_fields_[k]]);
  }
  if (fields[h.participant].empty()) {
    core::ThrowInput(source_, line, "participant", "empty participant");
  }
  if (fields[h.session].empty()) core::ThrowInput(source_, line, "session", "empty session");
  if (snr_key_ >= 0) CheckSnr(fields, line);
  const auto trial = core::ParseInt(fields[h.trial]);
  if (!trial || *trial < 0) BadTrial(fields[h.trial], line);
  const std::uint32_t session = session_interner_.Intern(fields[h.session]);
  row->participant = participant_interner_.Intern(fields[h.participant]);
  if (!trials_.Insert(row->participant, session, *trial)) Duplicate(fields, line);

  row->audio = LabelOf(fields[h.audio], h.audio, line);
  row->video =
      (h.video >= 0 && !fields[h.video].empty()) ? LabelOf(fields[h.video], h.video, line) : -1;
  if (fields[h.response].empty()) core::ThrowInput(source_, line, "response", "missing response");
  row->response = LabelOf(fields[h.response], h.response, line);
  row->has_rt = h.rt >= 0 && !fields[h.rt].empty();
  row->rt_ms = row->has_rt ? ResponseTime(fields[h.rt], line) : 0;
  return true;
}

inline bool RowParser::IsPractice(std::string_view p, std::int64_t line) const {
  if (p == "0" || p == "false" || p == "FALSE" || p.empty()) return false;
  if (p == "1" || p == "true" || p == "TRUE") return true;
  BadPractice(p, line);
}

inline void RowParser::CheckSnr(const std::vector<std::string_view>& fields, std::int64_t line) {
  const std::uint32_t id = key_[snr_key_];
  if (id >= snr_checked_.size()) snr_checked_.resize(id + 1, false);
  if (snr_checked_[id]) return;
  if (!core::ParseDouble(fields[header_.snr])) BadSnr(fields[header_.snr], line);
  snr_checked_[id] = true;
}

inline int RowParser::LabelOf(std::string_view value, int column, std::int64_t line) const {
  const int label = labels_.Find(value);
  if (label < 0) UnknownLabel(value, column, line);
  return label;
}

inline double RowParser::ResponseTime(std::string_view value, std::int64_t line) const {
  const auto integer = core::ParseInt(value);
  const auto parsed =
      integer ? std::optional<double>(static_cast<double>(*integer)) : core::ParseDouble(value);
  if (!parsed) BadResponseTime(value, line);
  return *parsed;
}

}  // namespace plavis::analysis
