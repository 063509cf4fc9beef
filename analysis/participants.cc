#include "analysis/participants.h"

#include <algorithm>
#include <map>
#include <unordered_map>

#include "core/error.h"

namespace plavis::analysis {

std::vector<ParticipantRate> ParticipantRates(const LogCube& cube) {
  const ParticipantTrials& trials = cube.trials;
  const int snr_key = cube.KeyIndex("snr_db");
  const std::size_t conditions = cube.key_values[0].size();
  const std::size_t snrs = snr_key >= 0 ? cube.key_values[snr_key].size() : 1;
  std::vector<ParticipantRate> out;
  std::vector<ParticipantRate> cells(conditions * snrs);  // one participant's
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {
    std::fill(cells.begin(), cells.end(), ParticipantRate{});
    for (std::uint32_t s = 0; s < trials.SlotsOf(p); ++s) {
      const auto responses = trials.Of(p, s);
      if (responses.empty()) continue;
      const ParticipantTrials::Slot& slot = trials.slot(s);
      if (!cube.Selected(slot.audio, slot.video)) continue;
      const int stimulus = cube.StimulusOf(slot.audio, slot.video);
      ParticipantRate& rate = cells[slot.condition * snrs + slot.snr];
      rate.n += responses.size();
      for (int i = 0; i < responses.size(); ++i) rate.correct += responses[i] == stimulus;
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (cells[c].n == 0) continue;
      ParticipantRate rate = cells[c];
      rate.participant = p;
      rate.condition = static_cast<std::uint32_t>(c / snrs);
      rate.snr = static_cast<std::uint32_t>(c % snrs);
      out.push_back(rate);
    }
  }
  return out;
}

void ForEachParticipantMatrices(
    const LogCube& cube, const SharedLabels& labels,
    const std::function<void(std::uint32_t, const std::vector<ConfusionMatrix>&)>& visit) {
  const ParticipantTrials& trials = cube.trials;
  const std::size_t conditions = cube.key_values[0].size();
  std::vector<ConfusionMatrix> matrices(conditions,
                                        ConfusionMatrix::Zero(labels.stimuli, labels.responses));
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {
    for (auto& m : matrices) m.counts.setZero();
    for (std::uint32_t s = 0; s < trials.SlotsOf(p); ++s) {
      const auto responses = trials.Of(p, s);
      if (responses.empty()) continue;
      const ParticipantTrials::Slot& slot = trials.slot(s);
      if (!cube.Selected(slot.audio, slot.video)) continue;
      const int row = labels.row_of[cube.StimulusOf(slot.audio, slot.video)];
      Eigen::MatrixXd& counts = matrices[slot.condition].counts;
      for (int i = 0; i < responses.size(); ++i) counts(row, labels.column_of[responses[i]]) += 1;
    }
    visit(p, matrices);
  }
}

namespace {

/// Where a grouping's group of a given code lies in its GroupMatrices list (-1: not listed).
int GroupPosition(const std::vector<Group>& groups, std::uint64_t code) {
  const auto it = std::lower_bound(groups.begin(), groups.end(), code,
                                   [](const Group& g, std::uint64_t c) { return g.code < c; });
  return it != groups.end() && it->code == code ? static_cast<int>(it - groups.begin()) : -1;
}

/// Whether a grouping's columns are all built-in keys, which the participants' trials carry.
bool FromSlots(const std::vector<std::string>& columns) {
  return std::all_of(columns.begin(), columns.end(), [](const std::string& c) {
    return std::find(kBuiltInKeyColumns.begin(), kBuiltInKeyColumns.end(), c) !=
           kBuiltInKeyColumns.end();
  });
}

/// The key ids of a group from its code over `dims` (mixed radix, the last dimension fastest).
std::vector<std::uint32_t> KeyOfCode(const LogCube& cube, const std::vector<int>& dims,
                                     std::uint64_t code) {
  std::vector<std::uint32_t> key(cube.key_columns.size(), 0);
  for (std::size_t d = dims.size(); d-- > 0;) {
    const std::size_t size = cube.key_values[dims[d]].size();
    key[dims[d]] = static_cast<std::uint32_t>(code % size);
    code /= size;
  }
  return key;
}

/// Where each grouping's groups start in the ClusteredCounts, and the key columns (indices
/// into the cube's) of each grouping.
struct GroupingLayout {
  std::vector<std::size_t> first_group;
  std::vector<std::vector<int>> dims;

  /// The code of grouping i's group holding key ids `key` (as Group::code).
  std::uint64_t CodeOf(const LogCube& cube, std::size_t i,
                       const std::vector<std::uint32_t>& key) const {
    std::uint64_t code = 0;
    for (const int k : dims[i]) code = code * cube.key_values[k].size() + key[k];
    return code;
  }
};

/// Lays the groupings out one after the other in `out` (setting out.groups). Throws
/// InputError for a grouping by participant.
GroupingLayout LayOutGroupings(const LogCube& cube,
                               const std::vector<std::vector<std::string>>& columns,
                               const std::vector<const std::vector<Group>*>& groups,
                               ClusteredCounts& out) {
  GroupingLayout layout;
  layout.dims.resize(columns.size());
  for (std::size_t i = 0; i < columns.size(); ++i) {
    layout.first_group.push_back(out.groups);
    out.groups += groups[i]->size();
    for (const auto& c : columns[i]) {
      if (c == "participant") {
        throw core::InputError(
            "participant bootstrap: a grouping by participant has one participant per group");
      }
      layout.dims[i].push_back(cube.KeyIndex(c));
    }
  }
  return layout;
}

/// For each grouping, the slot grouping it is summed from (-1: none): a grouping made of some
/// of another slot grouping's columns (the conditions pooled over SNRs from the condition ×
/// SNR groups) is summed from it instead of being counted.
std::vector<int> CoarserGroupings(const std::vector<std::vector<std::string>>& columns) {
  const std::size_t n = columns.size();
  std::vector<int> coarsens(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n && coarsens[i] < 0; ++j) {
      const bool subset = std::all_of(columns[i].begin(), columns[i].end(), [&](const auto& c) {
        return std::find(columns[j].begin(), columns[j].end(), c) != columns[j].end();
      });
      if (j != i && FromSlots(columns[j]) && columns[j].size() > columns[i].size() && subset &&
          coarsens[j] < 0) {
        coarsens[i] = static_cast<int>(j);
      }
    }
  }
  return coarsens;
}

/// out.sum_of: the finer groups each summed group is the sum of.
void AddSums(const LogCube& cube, const GroupingLayout& layout,
             const std::vector<const std::vector<Group>*>& groups, const std::vector<int>& coarsens,
             ClusteredCounts& out) {
  out.sum_of.resize(out.groups);
  for (std::size_t i = 0; i < coarsens.size(); ++i) {
    if (coarsens[i] < 0) continue;
    const std::size_t j = static_cast<std::size_t>(coarsens[i]);
    for (std::size_t g = 0; g < groups[j]->size(); ++g) {
      const std::uint64_t code =
          layout.CodeOf(cube, i, KeyOfCode(cube, layout.dims[j], (*groups[j])[g].code));
      const int to = GroupPosition(*groups[i], code);
      if (to >= 0) {
        out.sum_of[layout.first_group[i] + to].push_back(
            static_cast<std::uint32_t>(layout.first_group[j] + g));
      }
    }
  }
}

/// The groupings counted from the participants' trials (slot groupings not summed), with each
/// slot's group in each of them (-1: none) and each selected slot's stimulus row (-1: not in
/// the selection).
struct SlotGroups {
  std::vector<std::size_t> counted;
  std::vector<std::vector<int>> group;  ///< [counted grouping][slot]
  std::vector<int> row;                 ///< [slot]
};

SlotGroups GroupSlots(const LogCube& cube, const SharedLabels& labels,
                      const std::vector<std::vector<std::string>>& columns,
                      const std::vector<const std::vector<Group>*>& groups,
                      const GroupingLayout& layout, const std::vector<int>& coarsens) {
  const ParticipantTrials& trials = cube.trials;
  const int snr_key = cube.KeyIndex("snr_db"), vowel_key = cube.KeyIndex("vowel");
  SlotGroups out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (coarsens[i] < 0 && FromSlots(columns[i])) out.counted.push_back(i);
  }
  out.group.assign(out.counted.size(), std::vector<int>(trials.slots(), -1));
  out.row.assign(trials.slots(), -1);
  std::vector<std::uint32_t> key(cube.key_columns.size(), 0);
  for (std::uint32_t s = 0; s < trials.slots(); ++s) {
    const ParticipantTrials::Slot& slot = trials.slot(s);
    if (!cube.Selected(slot.audio, slot.video)) continue;
    out.row[s] = labels.row_of[cube.StimulusOf(slot.audio, slot.video)];
    key[0] = slot.condition;
    if (snr_key >= 0) key[snr_key] = slot.snr;
    if (vowel_key >= 0) key[vowel_key] = slot.vowel;
    for (std::size_t c = 0; c < out.counted.size(); ++c) {
      const int g =
          GroupPosition(*groups[out.counted[c]], layout.CodeOf(cube, out.counted[c], key));
      if (g >= 0) out.group[c][s] = static_cast<int>(layout.first_group[out.counted[c]]) + g;
    }
  }
  return out;
}

/// The groupings the slots cannot give (other columns than the built-in keys), counted from
/// the cube's cells, and the selected cells of each participant. Throws InputError when such
/// a grouping exists and the cube has no participant key.
struct CellGroups {
  std::vector<std::size_t> groupings;
  std::vector<std::vector<std::uint32_t>> cells_of;  ///< [participant] cell ids
};

CellGroups CellsByParticipant(const LogCube& cube,
                              const std::vector<std::vector<std::string>>& columns,
                              const std::vector<int>& coarsens) {
  const ParticipantTrials& trials = cube.trials;
  CellGroups out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (coarsens[i] < 0 && !FromSlots(columns[i])) out.groupings.push_back(i);
  }
  if (out.groupings.empty()) return out;
  const int participant_key = cube.KeyIndex("participant");
  if (participant_key < 0) {
    throw core::InputError(cube.source +
                           ": the participant bootstrap of groups by columns other than "
                           "condition, snr_db and vowel needs 'participant' as a key column");
  }
  out.cells_of.resize(trials.participants());
  std::unordered_map<std::string, std::uint32_t> index;
  for (std::uint32_t p = 0; p < trials.participants(); ++p) index[trials.participant(p)] = p;
  for (std::uint32_t c = 0; c < cube.cells.size(); ++c) {
    const auto& cell = cube.cells[c];
    if (!cube.Selected(cell.audio, cell.video)) continue;
    out.cells_of[index.at(cube.key_values[participant_key][cell.key[participant_key]])].push_back(
        c);
  }
  return out;
}

/// Counts every participant's groups into out.entries, one participant after the other.
void CountParticipants(const LogCube& cube, const SharedLabels& labels,
                       const std::vector<const std::vector<Group>*>& groups,
                       const GroupingLayout& layout, const SlotGroups& slots,
                       const CellGroups& cells, ClusteredCounts& out) {
  const ParticipantTrials& trials = cube.trials;
  const std::size_t cell_count = labels.stimuli.size() * labels.responses.size();
  std::vector<std::uint32_t> scratch(out.groups * cell_count, 0), touched;
  const auto add = [&](std::size_t group, int row, int column, std::uint32_t count) {
    const auto cell = static_cast<std::uint32_t>(
        group * cell_count + row * labels.responses.size() + static_cast<std::size_t>(column));
    if (scratch[cell] == 0) touched.push_back(cell);
    scratch[cell] += count;
  };
  // At most one entry per trial and counted grouping, and per cube cell and other grouping:
  // reserved at once (pages never written are never touched), so the list is never copied.
  out.entries.reserve(static_cast<std::size_t>(cube.stats.trials) * slots.counted.size() +
                      cube.cells.size() * cells.groupings.size());
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {
    for (std::uint32_t s = 0; s < trials.SlotsOf(p); ++s) {
      if (slots.row[s] < 0) continue;
      const auto responses = trials.Of(p, s);
      for (int k = 0; k < responses.size(); ++k) {
        const int column = labels.column_of[responses[k]];
        for (std::size_t c = 0; c < slots.counted.size(); ++c) {
          if (slots.group[c][s] >= 0) add(slots.group[c][s], slots.row[s], column, 1);
        }
      }
    }
    for (const std::size_t i : cells.groupings) {
      for (const std::uint32_t c : cells.cells_of[p]) {
        const auto& cell = cube.cells[c];
        const int g = GroupPosition(*groups[i], layout.CodeOf(cube, i, cell.key));
        if (g < 0) continue;
        add(layout.first_group[i] + g, labels.row_of[cube.StimulusOf(cell.audio, cell.video)],
            labels.column_of[cell.response], static_cast<std::uint32_t>(cell.count));
      }
    }
    out.AddParticipant(scratch, touched);
  }
}

}  // namespace

ClusteredCounts ClusteredCountsOf(const LogCube& cube, const SharedLabels& labels,
                                  const std::vector<std::vector<std::string>>& columns,
                                  const std::vector<const std::vector<Group>*>& groups) {
  ClusteredCounts out;
  out.stimuli = labels.stimuli;
  out.responses = labels.responses;
  const GroupingLayout layout = LayOutGroupings(cube, columns, groups, out);
  const std::vector<int> coarsens = CoarserGroupings(columns);
  AddSums(cube, layout, groups, coarsens, out);
  const SlotGroups slots = GroupSlots(cube, labels, columns, groups, layout, coarsens);
  const CellGroups cells = CellsByParticipant(cube, columns, coarsens);
  CountParticipants(cube, labels, groups, layout, slots, cells, out);
  return out;
}

}  // namespace plavis::analysis
