#pragma once
// Indexing of the response-log reader (internal to the reader, response_log.cc and
// log_rows.cc): the distinct values of a column as small integers, and the cells of the cube
// (one per distinct key ids × audio × video × response) with their ParticipantTrials slots.
// On the reader's hot path: the lookups are inline.

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "analysis/response_log.h"

namespace plavis::analysis {

/// Hash of strings that also looks up string_views (no temporary string per lookup).
struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};

/// Values of at most 7 bytes packed into an integer (with their length in the top byte unused
/// by ASCII text), for comparisons without string hashing. 0 = does not fit.
inline std::uint64_t PackShort(std::string_view value) {
  if (value.size() > 7) return 0;
  // Byte by byte in registers: a memcpy into the integer then a load of the whole of it stalls
  // on store forwarding (it was a tenth of the reader's time).
  std::uint64_t packed = static_cast<std::uint64_t>(value.size() + 1) << 56;
  for (std::size_t i = 0; i < value.size(); ++i) {
    packed |= static_cast<std::uint64_t>(static_cast<unsigned char>(value[i])) << (8 * i);
  }
  return packed;
}

/// Maps the distinct values of one column to small integers (0, 1, ... in order of first
/// appearance), with a one-entry cache since consecutive rows often repeat a value (same
/// participant, same condition).
class Interner {
 public:
  std::uint32_t Intern(std::string_view value) {
    // Few short distinct values (conditions, SNRs, vowels): a linear scan of packed integers.
    const std::uint64_t packed = PackShort(value);
    if (packed != 0) {
      if (packed == last_packed_) return last_;
      for (std::size_t i = 0; i < short_.size(); ++i) {
        if (short_[i].first == packed) {
          last_packed_ = packed;
          return last_ = short_[i].second;
        }
      }
    } else if (!values_.empty() && value == values_[last_]) {
      return last_;
    }
    last_packed_ = packed;
    auto it = ids_.find(value);
    if (it == ids_.end()) {
      it = ids_.emplace(std::string(value), static_cast<std::uint32_t>(values_.size())).first;
      values_.emplace_back(value);
      if (packed != 0 && short_.size() < kMaxShort) short_.emplace_back(packed, it->second);
    }
    last_ = it->second;
    return last_;
  }
  const std::vector<std::string>& values() const { return values_; }

 private:
  static constexpr std::size_t kMaxShort = 16;
  std::unordered_map<std::string, std::uint32_t, StringHash, std::equal_to<>> ids_;
  std::vector<std::string> values_;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> short_;
  std::uint32_t last_ = 0;
  std::uint64_t last_packed_ = 0;
};

/// Cell ids by 64-bit code: open addressing with linear probing in a power-of-two table (no
/// division, no node per entry), half full at most.
class CodeIndex {
 public:
  /// The id of `code`, or `next` (then *inserted = true) when it is new.
  std::uint32_t Find(std::uint64_t code, std::uint32_t next, bool* inserted) {
    if (2 * (size_ + 1) > keys_.size()) Grow();
    std::size_t i = Slot(code);
    while (used_[i]) {
      if (keys_[i] == code) {
        *inserted = false;
        return ids_[i];
      }
      i = (i + 1) & (keys_.size() - 1);
    }
    used_[i] = 1;
    keys_[i] = code;
    ids_[i] = next;
    ++size_;
    *inserted = true;
    return next;
  }

 private:
  std::size_t Slot(std::uint64_t code) const {
    return static_cast<std::size_t>((code * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void Grow() {
    const std::vector<std::uint64_t> keys = std::move(keys_);
    const std::vector<std::uint32_t> ids = std::move(ids_);
    const std::vector<std::uint8_t> used = std::move(used_);
    const std::size_t capacity = keys.empty() ? 1024 : 2 * keys.size();
    shift_ = 64 - static_cast<int>(std::log2(static_cast<double>(capacity)) + 0.5);
    keys_.assign(capacity, 0);
    ids_.assign(capacity, 0);
    used_.assign(capacity, 0);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (!used[i]) continue;
      std::size_t j = Slot(keys[i]);
      while (used_[j]) j = (j + 1) & (capacity - 1);
      used_[j] = 1;
      keys_[j] = keys[i];
      ids_[j] = ids[i];
    }
  }
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::uint8_t> used_;
  std::size_t size_ = 0;
  int shift_ = 64;
};

/// The cells of the cube: the id in LogCube::cells of each distinct (key ids, audio, video,
/// response), and of each cell its slot in LogCube::trials, (condition, snr, vowel, audio,
/// video) under the raw key ids.
class CellIndex {
 public:
  /// `snr_key`, `vowel_key`: the positions of snr_db and vowel among the key columns, or -1.
  CellIndex(std::size_t n_keys, std::size_t n_labels, int snr_key, int vowel_key);

  /// The id of the row's cell, adding it to cube.cells (count 0) and its slot to cube.trials
  /// when it is new.
  std::uint32_t Find(const std::vector<std::uint32_t>& key, int audio, int video, int response,
                     LogCube& cube);
  /// The ParticipantTrials slot of cell `id`.
  std::uint32_t SlotOf(std::uint32_t id) const { return cell_slot_[id]; }

 private:
  void AddCell(const std::vector<std::uint32_t>& key, int audio, int video, int response,
               LogCube& cube);

  // Cell lookup (inline: once per row): a 64-bit code when every key id is < 1024 and the inventory
  // has < 63 labels (the usual case), the key's bytes as a string otherwise.
  bool codable_;
  int snr_key_, vowel_key_;
  CodeIndex code_index_;
  std::unordered_map<std::string, std::uint32_t> string_index_;
  std::string packed_;
  std::unordered_map<std::string, std::uint32_t> slot_index_;
  std::vector<std::uint32_t> cell_slot_;  // per cube cell
};

inline std::uint32_t CellIndex::Find(const std::vector<std::uint32_t>& key, int audio, int video,
                                     int response, LogCube& cube) {
  // Packed key: the key ids then audio, video, response, as raw bytes.
  bool small = codable_;
  std::uint64_t code = 0;
  for (std::size_t k = 0; small && k < key.size(); ++k) {
    small = key[k] < 1024;
    code = (code << 10) | key[k];
  }
  if (small) {
    code = (((code << 6 | static_cast<std::uint64_t>(audio)) << 6 |
             static_cast<std::uint64_t>(video + 1))
            << 6) |
           static_cast<std::uint64_t>(response);
    bool inserted;
    const std::uint32_t id =
        code_index_.Find(code, static_cast<std::uint32_t>(cube.cells.size()), &inserted);
    if (inserted) AddCell(key, audio, video, response, cube);
    return id;
  }
  packed_.assign(reinterpret_cast<const char*>(key.data()), key.size() * sizeof(std::uint32_t));
  const int tail[3] = {audio, video, response};
  packed_.append(reinterpret_cast<const char*>(tail), sizeof(tail));
  const auto [it, inserted] =
      string_index_.try_emplace(packed_, static_cast<std::uint32_t>(cube.cells.size()));
  if (inserted) AddCell(key, audio, video, response, cube);
  return it->second;
}

}  // namespace plavis::analysis
