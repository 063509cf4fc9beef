#include "analysis/response_log.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"
#include "core/line_reader.h"
#include "core/progress.h"
#include "core/text.h"

namespace plavis::analysis {

const std::vector<std::string> kLogColumns = {
    "participant", "session",         "block",           "trial",      "condition", "stimulus",
    "vowel",       "audio_consonant", "video_consonant", "snr_db",     "response",  "correct",
    "rt_ms",       "practice",        "presented_at",    "answered_at"};
const std::vector<std::string> kRequiredLogColumns = {"participant", "session",         "trial",
                                                      "condition",   "audio_consonant", "response"};

int LogCube::KeyIndex(const std::string& column) const {
  const auto it = std::find(key_columns.begin(), key_columns.end(), column);
  return it == key_columns.end() ? -1 : static_cast<int>(it - key_columns.begin());
}

namespace {

using core::Delimiter;

struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};

/// Maps the distinct values of one column to small integers, with a one-entry cache since
/// consecutive rows often repeat a value (same participant, same condition).
/// Values of at most 8 bytes packed into an integer (with their length in the top byte unused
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

/// The rank of a condition among the thesis's (experiment I: nil, natural, plf; experiment II:
/// ground_truth, then the trackers' appearance models), the others after them.
std::size_t ThesisRank(const std::string& condition) {
  static const std::vector<std::string> kOrder = {"nil",     "natural", "plf",    "ground_truth",
                                                  "tex_lin", "tex_cst", "la_lin", "la_cst"};
  return static_cast<std::size_t>(std::find(kOrder.begin(), kOrder.end(), condition) -
                                  kOrder.begin());
}

/// Finds the first line where (participant, session, trial) occurs, for the duplicate message.
std::int64_t FirstLineOf(const std::string& path, int p_col, int s_col, int t_col,
                         std::string_view participant, std::string_view session,
                         std::string_view trial, Delimiter delimiter) {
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

LogCube ReadResponseLog(const std::string& path, const FeatureTable& inventory,
                        const LogOptions& options) {
  const Delimiter delimiter = core::DelimiterForPath(path);
  core::LineReader reader(path);
  core::FieldSplitter splitter(delimiter);
  std::vector<std::string_view> fields;
  std::string split_error;
  std::string_view line;

  LogCube cube;
  cube.source = reader.path();
  cube.labels = inventory.labels();

  // Header.
  if (!reader.Next(line)) throw core::InputError(cube.source + ": empty file (expected a header)");
  if (!splitter.Split(line, fields, &split_error)) {
    core::ThrowInput(cube.source, 1, {}, split_error);
  }
  std::vector<std::string> header;
  for (const auto f : fields) header.emplace_back(core::Trim(f));
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  for (const auto& required : kRequiredLogColumns) {
    if (column(required) < 0) {
      std::string have;
      for (const auto& h : header) have += (have.empty() ? "" : ", ") + h;
      core::ThrowInput(cube.source, 1, {},
                       "missing required column '" + required + "' (the header has: " + have + ")");
    }
  }
  const int c_participant = column("participant"), c_session = column("session");
  const int c_trial = column("trial"), c_audio = column("audio_consonant");
  const int c_video = column("video_consonant"), c_response = column("response");
  const int c_practice = column("practice"), c_rt = column("rt_ms"), c_snr = column("snr_db");

  // Key columns: the fixed ones present in the file, then the extras.
  cube.key_columns = {"condition"};
  if (c_snr >= 0) cube.key_columns.push_back("snr_db");
  if (column("vowel") >= 0) cube.key_columns.push_back("vowel");
  for (const auto& extra : options.extra_keys) {
    if (column(extra) < 0) {
      std::string have;
      for (const auto& h : header) have += (have.empty() ? "" : ", ") + h;
      core::ThrowInput(cube.source, 1, {},
                       "no column '" + extra + "' to group by (the log's columns: " + have + ")");
    }
    if (std::find(cube.key_columns.begin(), cube.key_columns.end(), extra) ==
        cube.key_columns.end()) {
      cube.key_columns.push_back(extra);
    }
  }
  std::vector<int> key_fields;
  for (const auto& k : cube.key_columns) key_fields.push_back(column(k));
  const std::size_t n_keys = key_fields.size();

  std::vector<Interner> key_interners(n_keys);
  Interner session_interner;
  Interner participant_interner;
  // Slots of ParticipantTrials: (condition, snr, vowel, audio, video) under raw key ids.
  const int snr_key = cube.KeyIndex("snr_db"), vowel_key = cube.KeyIndex("vowel");
  std::unordered_map<std::string, std::uint32_t> slot_index;
  std::vector<std::uint32_t> cell_slot;  // per cube cell
  const auto slot_of_new_cell = [&](const LogCube::Cell& cell) {
    ParticipantTrials::Slot slot;
    slot.condition = cell.key[0];
    slot.snr = snr_key >= 0 ? cell.key[snr_key] : 0;
    slot.vowel = vowel_key >= 0 ? cell.key[vowel_key] : 0;
    slot.audio = cell.audio;
    slot.video = cell.video;
    const std::uint32_t parts[5] = {slot.condition, slot.snr, slot.vowel,
                                    static_cast<std::uint32_t>(slot.audio),
                                    static_cast<std::uint32_t>(slot.video)};
    const std::string key(reinterpret_cast<const char*>(parts), sizeof(parts));
    const auto [it, inserted] = slot_index.try_emplace(key, cube.trials.slots());
    if (inserted) cube.trials.AddSlot(slot);
    cell_slot.push_back(it->second);
  };
  TrialSet trials;
  // Cell lookup: a 64-bit code when every key id is < 1024 and the inventory has < 63 labels
  // (the usual case), the key's bytes as a string otherwise.
  CodeIndex cell_code_index;
  std::unordered_map<std::string, std::uint32_t> cell_index;
  const bool codable = n_keys <= 4 && cube.labels.size() < 63;
  std::string packed;
  std::vector<std::uint32_t> key(n_keys);
  std::vector<bool> snr_checked;  // per interned snr value: numeric check done
  if (cube.labels.size() > 255) {
    throw core::InputError(inventory.name() + ": " + std::to_string(cube.labels.size()) +
                           " labels; a response log is read with an inventory of at most 255");
  }

  // Label lookup with a cache per label string (inventory is small).
  std::unordered_map<std::string, int, StringHash, std::equal_to<>> label_ids;
  for (std::size_t i = 0; i < cube.labels.size(); ++i)
    label_ids.emplace(cube.labels[i], static_cast<int>(i));
  // Labels of one or two bytes (all of SAMPA's consonants) through a direct table.
  std::vector<std::int16_t> short_labels(1 << 16, -1);
  for (std::size_t i = 0; i < cube.labels.size(); ++i) {
    const std::string& l = cube.labels[i];
    if (l.size() == 1)
      short_labels[static_cast<unsigned char>(l[0])] = static_cast<std::int16_t>(i);
    if (l.size() == 2) {
      short_labels[static_cast<unsigned char>(l[0]) | (static_cast<unsigned char>(l[1]) << 8)] =
          static_cast<std::int16_t>(i);
    }
  }
  const auto label_of = [&](std::string_view value, int col) {
    if (value.size() == 1 || value.size() == 2) {
      const unsigned index = static_cast<unsigned char>(value[0]) |
                             (value.size() == 2 ? static_cast<unsigned char>(value[1]) << 8 : 0u);
      // A 1-byte label x and the 2-byte "x\0" cannot be confused: text has no NUL bytes.
      if (short_labels[index] >= 0) return static_cast<int>(short_labels[index]);
    }
    const auto it = label_ids.find(value);
    if (it == label_ids.end()) {
      core::ThrowInput(cube.source, reader.line_number(), header[col],
                       "unknown label '" + std::string(value) + "' (not in the inventory " +
                           inventory.name() + ")");
    }
    return it->second;
  };

  std::error_code ec;
  const auto file_size = static_cast<std::int64_t>(std::filesystem::file_size(path, ec));
  core::Progress progress("reading " + cube.source, ec ? 0 : file_size,
                          options.quiet || ec || file_size < (64 << 20));
  std::int64_t bytes = 0;

  const std::size_t n_fields = header.size();
  while (reader.Next(line)) {
    bytes += static_cast<std::int64_t>(line.size()) + 1;
    if (line.empty()) continue;
    if (!splitter.Split(line, fields, &split_error)) {
      core::ThrowInput(cube.source, reader.line_number(), {}, split_error);
    }
    if (fields.size() != n_fields) {
      core::ThrowInput(cube.source, reader.line_number(), {},
                       "expected " + std::to_string(n_fields) + " fields like the header, got " +
                           std::to_string(fields.size()));
    }
    ++cube.stats.rows;
    if ((cube.stats.rows & 0xFFFFF) == 0) progress.Update(bytes);

    if (c_practice >= 0) {
      const std::string_view p = fields[c_practice];
      bool practice;
      if (p == "0" || p == "false" || p == "FALSE" || p.empty()) {
        practice = false;
      } else if (p == "1" || p == "true" || p == "TRUE") {
        practice = true;
      } else {
        core::ThrowInput(cube.source, reader.line_number(), "practice",
                         "expected 0, 1, true or false, got '" + std::string(p) + "'");
      }
      if (practice && !options.selection.include_practice) {
        ++cube.stats.practice_skipped;
        continue;
      }
    }

    for (std::size_t k = 0; k < n_keys; ++k)
      key[k] = key_interners[k].Intern(fields[key_fields[k]]);
    if (fields[c_participant].empty()) {
      core::ThrowInput(cube.source, reader.line_number(), "participant", "empty participant");
    }
    if (fields[c_session].empty()) {
      core::ThrowInput(cube.source, reader.line_number(), "session", "empty session");
    }
    if (snr_key >= 0) {
      const std::uint32_t id = key[snr_key];
      if (id >= snr_checked.size()) {
        snr_checked.resize(id + 1, false);
      }
      if (!snr_checked[id]) {
        if (!core::ParseDouble(fields[c_snr])) {
          core::ThrowInput(cube.source, reader.line_number(), "snr_db",
                           "expected a number of dB, got '" + std::string(fields[c_snr]) + "'");
        }
        snr_checked[id] = true;
      }
    }
    const auto trial = core::ParseInt(fields[c_trial]);
    if (!trial || *trial < 0) {
      core::ThrowInput(
          cube.source, reader.line_number(), "trial",
          "expected a non-negative integer, got '" + std::string(fields[c_trial]) + "'");
    }
    const std::uint32_t session = session_interner.Intern(fields[c_session]);
    const std::uint32_t participant = participant_interner.Intern(fields[c_participant]);
    if (participant == cube.trials.participants()) {
      cube.trials.AddParticipant(std::string(fields[c_participant]));
    }
    if (!trials.Insert(participant, session, *trial)) {
      const std::int64_t here = reader.line_number();
      // The first occurrence is found by a second pass over the file (not for stdin).
      const std::int64_t first =
          path == "-" ? 0
                      : FirstLineOf(path, c_participant, c_session, c_trial, fields[c_participant],
                                    fields[c_session], fields[c_trial], delimiter);
      core::ThrowInput(cube.source, here, {},
                       "duplicate trial: participant '" + std::string(fields[c_participant]) +
                           "', session '" + std::string(fields[c_session]) + "', trial " +
                           std::string(fields[c_trial]) + " already appears " +
                           (first > 0 ? "on line " + std::to_string(first) : "earlier"));
    }

    const int audio = label_of(fields[c_audio], c_audio);
    const int video =
        (c_video >= 0 && !fields[c_video].empty()) ? label_of(fields[c_video], c_video) : -1;
    if (fields[c_response].empty()) {
      core::ThrowInput(cube.source, reader.line_number(), "response", "missing response");
    }
    const int response = label_of(fields[c_response], c_response);
    double rt = 0;
    bool has_rt = false;
    if (c_rt >= 0 && !fields[c_rt].empty()) {
      const auto integer = core::ParseInt(fields[c_rt]);
      const auto value = integer ? std::optional<double>(static_cast<double>(*integer))
                                 : core::ParseDouble(fields[c_rt]);
      if (!value) {
        core::ThrowInput(
            cube.source, reader.line_number(), "rt_ms",
            "expected a number of milliseconds, got '" + std::string(fields[c_rt]) + "'");
      }
      rt = *value;
      has_rt = true;
    }

    // Packed key: the key ids then audio, video, response, as raw bytes.
    std::uint32_t cell_id;
    bool small = codable;
    std::uint64_t code = 0;
    for (std::size_t k = 0; small && k < n_keys; ++k) {
      small = key[k] < 1024;
      code = (code << 10) | key[k];
    }
    if (small) {
      code = (((code << 6 | static_cast<std::uint64_t>(audio)) << 6 |
               static_cast<std::uint64_t>(video + 1))
              << 6) |
             static_cast<std::uint64_t>(response);
      bool inserted;
      cell_id =
          cell_code_index.Find(code, static_cast<std::uint32_t>(cube.cells.size()), &inserted);
      if (inserted) {
        cube.cells.push_back({key, audio, video, response, 0, 0, 0});
        slot_of_new_cell(cube.cells.back());
      }
    } else {
      packed.assign(reinterpret_cast<const char*>(key.data()), n_keys * sizeof(std::uint32_t));
      const int tail[3] = {audio, video, response};
      packed.append(reinterpret_cast<const char*>(tail), sizeof(tail));
      const auto [it, inserted] =
          cell_index.try_emplace(packed, static_cast<std::uint32_t>(cube.cells.size()));
      if (inserted) {
        cube.cells.push_back({key, audio, video, response, 0, 0, 0});
        slot_of_new_cell(cube.cells.back());
      }
      cell_id = it->second;
    }
    LogCube::Cell& cell = cube.cells[cell_id];
    cell.count += 1;
    if (has_rt) {
      cell.rt_sum_ms += rt;
      cell.rt_count += 1;
    }
    ++cube.stats.trials;
    if (video >= 0 && video != audio) ++cube.stats.incongruent;
    cube.trials.Add(participant, cell_slot[cell_id], response);
  }
  progress.Finish();
  cube.stats.participant_sessions = static_cast<std::int64_t>(trials.sessions());

  // Order key values: snr_db numerically, the others by first appearance; remap the cells.
  cube.key_values.resize(n_keys);
  std::vector<std::vector<std::uint32_t>> ranks;
  for (std::size_t k = 0; k < n_keys; ++k) {
    const auto& values = key_interners[k].values();
    std::vector<std::uint32_t> order(values.size());
    std::iota(order.begin(), order.end(), 0);
    if (cube.key_columns[k] == "snr_db") {
      std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return *core::ParseDouble(values[a]) < *core::ParseDouble(values[b]);
      });
    }
    if (k == 0) {  // conditions: the thesis's first, in its order, then the others
      std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return ThesisRank(values[a]) < ThesisRank(values[b]);
      });
    }
    std::vector<std::uint32_t> rank(values.size());
    for (std::size_t r = 0; r < order.size(); ++r) {
      rank[order[r]] = static_cast<std::uint32_t>(r);
      cube.key_values[k].push_back(values[order[r]]);
    }
    for (auto& cell : cube.cells) cell.key[k] = rank[cell.key[k]];
    ranks.push_back(std::move(rank));
  }
  const auto rank_of = [&](int k) { return k >= 0 ? ranks[k] : std::vector<std::uint32_t>(); };
  cube.trials.RemapKeys(ranks[0], rank_of(snr_key), rank_of(vowel_key));
  cube.trials.ShrinkToFit();
  cube.selection = options.selection;
  return cube;
}

}  // namespace plavis::analysis
