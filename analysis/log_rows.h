#pragma once
// The row parser of the response-log reader (internal to the reader, response_log.cc): one
// data row's fields checked and turned into key ids, participant, labels and response time,
// and the duplicate-trial check.

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "analysis/log_cells.h"
#include "analysis/log_header.h"
#include "core/line_reader.h"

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
  void CheckNewTrial(const std::vector<std::string_view>& fields, std::int64_t line,
                     std::uint32_t participant, std::uint32_t session, std::int64_t trial);
  int LabelOf(std::string_view value, int column, std::int64_t line) const;
  bool ResponseTime(std::string_view value, std::int64_t line, double* rt_ms) const;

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

}  // namespace plavis::analysis
