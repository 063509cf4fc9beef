#include "analysis/response_log.h"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <string_view>

#include "analysis/log_cells.h"
#include "analysis/log_header.h"
#include "analysis/log_rows.h"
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
const std::vector<std::string> kBuiltInKeyColumns = {"condition", "snr_db", "vowel"};

int LogCube::KeyIndex(const std::string& column) const {
  const auto it = std::find(key_columns.begin(), key_columns.end(), column);
  return it == key_columns.end() ? -1 : static_cast<int>(it - key_columns.begin());
}

namespace {

/// The rank of a condition among the thesis's (experiment I: nil, natural, plf; experiment II:
/// ground_truth, then the trackers' appearance models), the others after them.
std::size_t ThesisRank(const std::string& condition) {
  static const std::vector<std::string> kOrder = {"nil",     "natural", "plf",    "ground_truth",
                                                  "tex_lin", "tex_cst", "la_lin", "la_cst"};
  return static_cast<std::size_t>(std::find(kOrder.begin(), kOrder.end(), condition) -
                                  kOrder.begin());
}

/// Reads every data row after the header: each checked by the parser, counted into its cell
/// and into the participant's trials, with a progress bar for large files.
void ReadRows(core::LineReader& reader, core::FieldSplitter& splitter, std::size_t n_fields,
              RowParser& parser, const std::string& path, bool quiet, LogCube& cube) {
  std::vector<std::string_view> fields;
  std::string split_error;
  std::string_view line;
  CellIndex cells(cube.key_columns.size(), cube.labels.size(), cube.KeyIndex("snr_db"),
                  cube.KeyIndex("vowel"));
  LogRow row;
  std::error_code ec;
  const auto file_size = static_cast<std::int64_t>(std::filesystem::file_size(path, ec));
  core::Progress progress("reading " + cube.source, ec ? 0 : file_size,
                          quiet || ec || file_size < (64 << 20));
  std::int64_t bytes = 0;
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
    if (!parser.Parse(fields, reader.line_number(), &row)) {
      ++cube.stats.practice_skipped;
      continue;
    }
    if (row.participant == cube.trials.participants()) {
      cube.trials.AddParticipant(std::string(fields[parser.header().participant]));
    }
    const std::uint32_t id = cells.Find(parser.key(), row.audio, row.video, row.response, cube);
    LogCube::Cell& cell = cube.cells[id];
    cell.count += 1;
    if (row.has_rt) {
      cell.rt_sum_ms += row.rt_ms;
      cell.rt_count += 1;
    }
    ++cube.stats.trials;
    if (row.video >= 0 && row.video != row.audio) ++cube.stats.incongruent;
    cube.trials.Add(row.participant, cells.SlotOf(id), row.response);
  }
  progress.Finish();
}

/// Orders the key values (snr_db numerically, conditions in the thesis's order, the others by
/// first appearance) and renumbers the cells' and the participant trials' key ids.
void OrderKeyValues(const std::vector<Interner>& interners, LogCube& cube) {
  const std::size_t n_keys = interners.size();
  cube.key_values.resize(n_keys);
  std::vector<std::vector<std::uint32_t>> ranks;
  for (std::size_t k = 0; k < n_keys; ++k) {
    const auto& values = interners[k].values();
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
  const int snr_key = cube.KeyIndex("snr_db"), vowel_key = cube.KeyIndex("vowel");
  const auto rank_of = [&](int k) { return k >= 0 ? ranks[k] : std::vector<std::uint32_t>(); };
  cube.trials.RemapKeys(ranks[0], rank_of(snr_key), rank_of(vowel_key));
}

}  // namespace

LogCube ReadResponseLog(const std::string& path, const FeatureTable& inventory,
                        const LogOptions& options) {
  const core::Delimiter delimiter = core::DelimiterForPath(path);
  core::LineReader reader(path);
  core::FieldSplitter splitter(delimiter);
  LogCube cube;
  cube.source = reader.path();
  cube.labels = inventory.labels();
  const LogHeader header = ReadLogHeader(reader, splitter, cube.source);
  cube.key_columns = KeyColumnsOf(header, options.extra_keys, cube.source);
  if (cube.labels.size() > 255) {
    throw core::InputError(inventory.name() + ": " + std::to_string(cube.labels.size()) +
                           " labels; a response log is read with an inventory of at most 255");
  }
  RowParser parser(header, cube.key_columns, cube.labels, inventory.name(), cube.source, path,
                   delimiter, options.selection.include_practice);
  ReadRows(reader, splitter, header.names.size(), parser, path, options.quiet, cube);
  cube.stats.participant_sessions = static_cast<std::int64_t>(parser.sessions());
  OrderKeyValues(parser.key_interners(), cube);
  cube.trials.ShrinkToFit();
  cube.selection = options.selection;
  return cube;
}

}  // namespace plavis::analysis
