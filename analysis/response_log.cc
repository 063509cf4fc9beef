#include "analysis/response_log.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>
#include <string_view>
#include <unordered_map>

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
  std::uint64_t packed = static_cast<std::uint64_t>(value.size() + 1) << 56;
  std::memcpy(&packed, value.data(), value.size());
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

/// Trials seen per participant-session: one bit per trial number, plus the line where each
/// was first seen is recomputed only when a duplicate is found (a second, rare pass).
class TrialSet {
 public:
  /// Returns false if (participant, session, trial) was already seen.
  bool Insert(std::uint32_t participant, std::uint32_t session, std::int64_t trial) {
    const std::uint64_t key = (static_cast<std::uint64_t>(participant) << 32) | session;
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
  std::size_t sessions() const { return bits_.size(); }

 private:
  std::unordered_map<std::uint64_t, std::vector<std::uint64_t>> bits_;
  std::vector<std::uint64_t>* current_ = nullptr;
  std::uint64_t current_key_ = 0;
};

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
      core::ThrowInput(cube.source, 1, {}, "no column '" + extra + "' to group by");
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
  const int snr_key_index = cube.KeyIndex("snr_db");
  // Per-participant tallies under raw (first-appearance) ids, remapped at the end.
  const std::size_t n_labels = cube.labels.size();
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> tally_matrices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::array<std::uint32_t, 2>>>
      tally_rates;
  std::uint64_t last_pc = ~std::uint64_t{0};
  std::vector<std::uint32_t>* pc_matrix = nullptr;
  std::vector<std::array<std::uint32_t, 2>>* pc_rates = nullptr;  // indexed by SNR id
  TrialSet trials;
  // Cell lookup: a 64-bit code when every key id is < 1024 and the inventory has < 63 labels
  // (the usual case), the key's bytes as a string otherwise.
  std::unordered_map<std::uint64_t, std::uint32_t> cell_code_index;
  std::unordered_map<std::string, std::uint32_t> cell_index;
  const bool codable = n_keys <= 4 && cube.labels.size() < 63;
  std::string packed;
  std::vector<std::uint32_t> key(n_keys);
  std::vector<bool> snr_checked;  // per interned snr value: numeric check done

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
  const int snr_key = cube.KeyIndex("snr_db");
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
      if (practice && !options.include_practice) {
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
      const auto [it, inserted] =
          cell_code_index.try_emplace(code, static_cast<std::uint32_t>(cube.cells.size()));
      if (inserted) cube.cells.push_back({key, audio, video, response, 0, 0, 0});
      cell_id = it->second;
    } else {
      packed.assign(reinterpret_cast<const char*>(key.data()), n_keys * sizeof(std::uint32_t));
      const int tail[3] = {audio, video, response};
      packed.append(reinterpret_cast<const char*>(tail), sizeof(tail));
      const auto [it, inserted] =
          cell_index.try_emplace(packed, static_cast<std::uint32_t>(cube.cells.size()));
      if (inserted) cube.cells.push_back({key, audio, video, response, 0, 0, 0});
      cell_id = it->second;
    }
    LogCube::Cell& cell = cube.cells[cell_id];
    cell.count += 1;
    if (has_rt) {
      cell.rt_sum_ms += rt;
      cell.rt_count += 1;
    }
    ++cube.stats.trials;
    const bool congruent = video < 0 || video == audio;
    if (!congruent) ++cube.stats.incongruent;
    if (congruent || options.tallies.include_incongruent) {
      const int stimulus =
          options.tallies.stimulus == StimulusSide::kVideo && video >= 0 ? video : audio;
      const std::uint64_t pc = (static_cast<std::uint64_t>(participant) << 32) | key[0];
      if (pc != last_pc) {
        auto& m = tally_matrices[{participant, key[0]}];
        if (m.empty()) m.assign(n_labels * n_labels, 0);
        pc_matrix = &m;
        pc_rates = &tally_rates[{participant, key[0]}];
        last_pc = pc;
      }
      ++(*pc_matrix)[stimulus * n_labels + response];
      const std::uint32_t snr_id = snr_key_index >= 0 ? key[snr_key_index] : 0;
      if (snr_id >= pc_rates->size()) pc_rates->resize(snr_id + 1, {0, 0});
      auto& rate = (*pc_rates)[snr_id];
      ++rate[0];
      if (response == stimulus) ++rate[1];
    }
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
    std::vector<std::uint32_t> rank(values.size());
    for (std::size_t r = 0; r < order.size(); ++r) {
      rank[order[r]] = static_cast<std::uint32_t>(r);
      cube.key_values[k].push_back(values[order[r]]);
    }
    for (auto& cell : cube.cells) cell.key[k] = rank[cell.key[k]];
    ranks.push_back(std::move(rank));
  }
  cube.tallies.participants = participant_interner.values();
  for (auto& [pc, m] : tally_matrices) {
    cube.tallies.matrices[{pc.first, ranks[0][pc.second]}] = std::move(m);
  }
  for (const auto& [pc, by_snr] : tally_rates) {
    for (std::uint32_t s = 0; s < by_snr.size(); ++s) {
      if (by_snr[s][0] == 0) continue;
      cube.tallies.rates[{pc.first, ranks[0][pc.second],
                          snr_key_index >= 0 ? ranks[snr_key_index][s] : 0}] = by_snr[s];
    }
  }
  return cube;
}

std::vector<Group> GroupMatrices(const LogCube& cube, const std::vector<std::string>& columns,
                                 const GroupOptions& options) {
  std::vector<int> dims;
  for (const auto& c : columns) {
    const int k = cube.KeyIndex(c);
    if (k < 0) {
      std::string have;
      for (const auto& h : cube.key_columns) have += (have.empty() ? "" : ", ") + h;
      throw core::InputError(cube.source + ": cannot group by '" + c +
                             "' (groupable columns: " + have + "; add others with --by)");
    }
    dims.push_back(k);
  }
  const auto included = [&](const LogCube::Cell& cell) {
    return options.include_incongruent || cube.Congruent(cell);
  };
  const auto stimulus_of = [&](const LogCube::Cell& cell) {
    return options.stimulus == StimulusSide::kVideo && cell.video >= 0 ? cell.video : cell.audio;
  };

  // Shared labels, in inventory order.
  std::vector<bool> is_stimulus(cube.labels.size(), false), is_response(cube.labels.size(), false);
  for (const auto& cell : cube.cells) {
    if (!included(cell)) continue;
    is_stimulus[stimulus_of(cell)] = true;
    is_response[cell.response] = true;
  }
  std::vector<std::string> stimuli, responses;
  std::vector<int> row_of(cube.labels.size(), -1), column_of(cube.labels.size(), -1);
  for (std::size_t i = 0; i < cube.labels.size(); ++i) {
    if (is_stimulus[i]) {
      row_of[i] = static_cast<int>(stimuli.size());
      stimuli.push_back(cube.labels[i]);
    }
    if (is_stimulus[i] || is_response[i]) {
      column_of[i] = static_cast<int>(responses.size());
      responses.push_back(cube.labels[i]);
    }
  }

  // Every combination of observed values (mixed radix over the grouping columns).
  std::size_t n_groups = 1;
  for (const int k : dims) n_groups *= cube.key_values[k].size();
  std::vector<Group> groups(n_groups);
  for (std::size_t g = 0; g < n_groups; ++g) {
    std::size_t rest = g;
    std::vector<std::string> values(dims.size());
    for (std::size_t d = dims.size(); d-- > 0;) {
      const auto& vs = cube.key_values[dims[d]];
      values[d] = vs[rest % vs.size()];
      rest /= vs.size();
    }
    groups[g].values = std::move(values);
    groups[g].matrix = ConfusionMatrix::Zero(stimuli, responses);
  }
  for (const auto& cell : cube.cells) {
    if (!included(cell)) continue;
    std::size_t g = 0;
    for (const int k : dims) g = g * cube.key_values[k].size() + cell.key[k];
    groups[g].matrix.counts(row_of[stimulus_of(cell)], column_of[cell.response]) += cell.count;
    groups[g].rt_mean_ms_sum += cell.rt_sum_ms;
    groups[g].rt_count += cell.rt_count;
  }
  return groups;
}

std::vector<McGurkRow> McGurkTable(const LogCube& cube) {
  const int k_condition = cube.KeyIndex("condition");
  const int k_vowel = cube.KeyIndex("vowel");
  const int k_snr = cube.KeyIndex("snr_db");
  const auto value = [&](int k, const LogCube::Cell& cell) {
    return k < 0 ? std::string() : cube.key_values[k][cell.key[k]];
  };
  // Incongruent pairs (vowel, audio, video), in order of first appearance.
  struct Pair {
    std::uint32_t vowel;
    int audio, video;
    bool operator<(const Pair& o) const {
      return std::tie(vowel, audio, video) < std::tie(o.vowel, o.audio, o.video);
    }
  };
  std::vector<Pair> pairs;
  for (const auto& cell : cube.cells) {
    if (cube.Congruent(cell)) continue;
    const Pair p{k_vowel < 0 ? 0u : cell.key[k_vowel], cell.audio, cell.video};
    if (std::find_if(pairs.begin(), pairs.end(),
                     [&](const Pair& q) { return !(q < p) && !(p < q); }) == pairs.end()) {
      pairs.push_back(p);
    }
  }
  // Rows keyed by (condition, vowel, audio, video, snr) in a sorted map of indices.
  std::map<std::tuple<std::uint32_t, std::uint32_t, int, int, std::uint32_t>, McGurkRow> rows;
  const auto add = [&](const LogCube::Cell& cell, int video_label) {
    const std::uint32_t c = cell.key[k_condition];
    const std::uint32_t v = k_vowel < 0 ? 0u : cell.key[k_vowel];
    const std::uint32_t s = k_snr < 0 ? 0u : cell.key[k_snr];
    auto& row = rows[{c, v, cell.audio, video_label, s}];
    if (row.response_counts.empty()) {
      row.condition = value(k_condition, cell);
      row.vowel = value(k_vowel, cell);
      row.audio = cube.labels[cell.audio];
      row.video = cube.labels[video_label];
      row.snr_db = value(k_snr, cell);
      row.response_counts.assign(cube.labels.size(), 0);
    }
    row.n += cell.count;
    if (cell.response == cell.audio) row.audio_answers += cell.count;
    if (cell.response == video_label) row.video_answers += cell.count;
    row.response_counts[cell.response] += cell.count;
  };
  for (const auto& cell : cube.cells) {
    const std::uint32_t v = k_vowel < 0 ? 0u : cell.key[k_vowel];
    if (!cube.Congruent(cell)) {
      add(cell, cell.video);
      continue;
    }
    // Reference rows: congruent tokens of a McGurk pair's vowel and consonants.
    for (const Pair& p : pairs) {
      if (p.vowel == v && (cell.audio == p.audio || cell.audio == p.video)) {
        add(cell, cell.audio);
        break;
      }
    }
  }
  std::vector<McGurkRow> out;
  for (auto& [key, row] : rows) out.push_back(std::move(row));
  return out;
}

}  // namespace plavis::analysis
