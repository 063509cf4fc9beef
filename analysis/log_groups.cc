// Grouping a log cube into confusion matrices, and its McGurk table (declared in
// response_log.h).
#include <algorithm>
#include <map>
#include <tuple>
#include <unordered_map>

#include "analysis/response_log.h"
#include "core/error.h"

namespace plavis::analysis {

SharedLabels SharedLabelsOf(const LogCube& cube) {
  std::vector<bool> is_stimulus(cube.labels.size(), false), is_response(cube.labels.size(), false);
  for (const auto& cell : cube.cells) {
    if (!cube.Selected(cell.audio, cell.video)) continue;
    is_stimulus[cube.StimulusOf(cell.audio, cell.video)] = true;
    is_response[cell.response] = true;
  }
  SharedLabels out;
  out.row_of.assign(cube.labels.size(), -1);
  out.column_of.assign(cube.labels.size(), -1);
  for (std::size_t i = 0; i < cube.labels.size(); ++i) {
    if (is_stimulus[i]) {
      out.row_of[i] = static_cast<int>(out.stimuli.size());
      out.stimuli.push_back(cube.labels[i]);
    }
    if (is_stimulus[i] || is_response[i]) {
      out.column_of[i] = static_cast<int>(out.responses.size());
      out.responses.push_back(cube.labels[i]);
    }
  }
  return out;
}

namespace {

/// Above this many combinations of the grouping columns' values, only the combinations that
/// hold trials are listed (e.g. --by participant,session with session ids of their own).
constexpr std::size_t kMaxCrossedGroups = 100000;

std::vector<int> KeyDimensions(const LogCube& cube, const std::vector<std::string>& columns) {
  std::vector<int> dims;
  for (const auto& c : columns) {
    const int k = cube.KeyIndex(c);
    if (k < 0) {
      std::string have;
      for (const auto& h : cube.key_columns) have += (have.empty() ? "" : ", ") + h;
      throw core::InputError(cube.source + ": cannot group by '" + c +
                             "': it was not read as a key column (key columns: " + have +
                             "; LogOptions::extra_keys adds columns of the log)");
    }
    dims.push_back(k);
  }
  return dims;
}

}  // namespace

std::vector<Group> GroupMatrices(const LogCube& cube, const std::vector<std::string>& columns) {
  const std::vector<int> dims = KeyDimensions(cube, columns);
  const SharedLabels labels = SharedLabelsOf(cube);
  // Every combination of observed values (mixed radix over the grouping columns), or, past
  // kMaxCrossedGroups, the combinations that hold trials of the selection.
  double product = 1;
  for (const int k : dims) product *= static_cast<double>(cube.key_values[k].size());
  if (product > 1e18) {
    throw core::InputError(cube.source +
                           ": grouping by these columns gives more than 10^18 "
                           "combinations of values");
  }
  const bool crossed = product <= static_cast<double>(kMaxCrossedGroups);
  const auto code_of = [&](const LogCube::Cell& cell) {
    std::uint64_t g = 0;
    for (const int k : dims) g = g * cube.key_values[k].size() + cell.key[k];
    return g;
  };
  std::vector<std::uint64_t> codes;
  if (crossed) {
    codes.resize(static_cast<std::size_t>(product));
    for (std::size_t g = 0; g < codes.size(); ++g) codes[g] = g;
  } else {
    for (const auto& cell : cube.cells) {
      if (cube.Selected(cell.audio, cell.video)) codes.push_back(code_of(cell));
    }
    std::sort(codes.begin(), codes.end());
    codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  }
  std::vector<Group> groups(codes.size());
  for (std::size_t g = 0; g < codes.size(); ++g) {
    std::uint64_t rest = codes[g];
    std::vector<std::string> values(dims.size());
    for (std::size_t d = dims.size(); d-- > 0;) {
      const auto& vs = cube.key_values[dims[d]];
      values[d] = vs[rest % vs.size()];
      rest /= vs.size();
    }
    groups[g].values = std::move(values);
    groups[g].code = codes[g];
    groups[g].matrix = ConfusionMatrix::Zero(labels.stimuli, labels.responses);
  }
  for (const auto& cell : cube.cells) {
    if (!cube.Selected(cell.audio, cell.video)) continue;
    const std::uint64_t code = code_of(cell);
    const std::size_t g =
        crossed ? code : std::lower_bound(codes.begin(), codes.end(), code) - codes.begin();
    groups[g].matrix.counts(labels.row_of[cube.StimulusOf(cell.audio, cell.video)],
                            labels.column_of[cell.response]) += cell.count;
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
