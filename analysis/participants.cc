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

bool FromSlots(const std::vector<std::string>& columns) {
  return std::all_of(columns.begin(), columns.end(), [](const std::string& c) {
    return c == "condition" || c == "snr_db" || c == "vowel";
  });
}

}  // namespace

namespace {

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

}  // namespace

ClusteredCounts ClusteredCountsOf(const LogCube& cube, const SharedLabels& labels,
                                  const std::vector<std::vector<std::string>>& columns,
                                  const std::vector<const std::vector<Group>*>& groups) {
  ClusteredCounts out;
  out.stimuli = labels.stimuli;
  out.responses = labels.responses;
  const std::size_t cells = labels.stimuli.size() * labels.responses.size();
  const std::size_t n = columns.size();
  std::vector<std::size_t> first_group;  // per grouping, its first group in `out`
  std::vector<std::vector<int>> dims(n);
  for (std::size_t i = 0; i < n; ++i) {
    first_group.push_back(out.groups);
    out.groups += groups[i]->size();
    for (const auto& c : columns[i]) {
      if (c == "participant") {
        throw core::InputError(
            "participant bootstrap: a grouping by participant has one participant per group");
      }
      dims[i].push_back(cube.KeyIndex(c));
    }
  }
  const auto code_of = [&](std::size_t i, const std::vector<std::uint32_t>& key) {
    std::uint64_t code = 0;
    for (const int k : dims[i]) code = code * cube.key_values[k].size() + key[k];
    return code;
  };
  // A grouping made of some of another slot grouping's columns is summed from it (the
  // conditions pooled over SNRs from the condition × SNR groups) instead of being counted.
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
  out.sum_of.resize(out.groups);
  for (std::size_t i = 0; i < n; ++i) {
    if (coarsens[i] < 0) continue;
    const std::size_t j = static_cast<std::size_t>(coarsens[i]);
    for (std::size_t g = 0; g < groups[j]->size(); ++g) {
      const int to =
          GroupPosition(*groups[i], code_of(i, KeyOfCode(cube, dims[j], (*groups[j])[g].code)));
      if (to >= 0)
        out.sum_of[first_group[i] + to].push_back(static_cast<std::uint32_t>(first_group[j] + g));
    }
  }
  // Each slot's group in every slot grouping counted from entries (-1: none).
  const ParticipantTrials& trials = cube.trials;
  const int snr_key = cube.KeyIndex("snr_db"), vowel_key = cube.KeyIndex("vowel");
  std::vector<std::size_t> counted;
  for (std::size_t i = 0; i < n; ++i) {
    if (coarsens[i] < 0 && FromSlots(columns[i])) counted.push_back(i);
  }
  std::vector<std::vector<int>> slot_group(counted.size(), std::vector<int>(trials.slots(), -1));
  std::vector<int> slot_row(trials.slots(), -1);
  std::vector<std::uint32_t> key(cube.key_columns.size(), 0);
  for (std::uint32_t s = 0; s < trials.slots(); ++s) {
    const ParticipantTrials::Slot& slot = trials.slot(s);
    if (!cube.Selected(slot.audio, slot.video)) continue;
    slot_row[s] = labels.row_of[cube.StimulusOf(slot.audio, slot.video)];
    key[0] = slot.condition;
    if (snr_key >= 0) key[snr_key] = slot.snr;
    if (vowel_key >= 0) key[vowel_key] = slot.vowel;
    for (std::size_t c = 0; c < counted.size(); ++c) {
      const int g = GroupPosition(*groups[counted[c]], code_of(counted[c], key));
      if (g >= 0) slot_group[c][s] = static_cast<int>(first_group[counted[c]]) + g;
    }
  }
  // Cube cells per participant, for the groupings the slots cannot give.
  std::vector<std::size_t> from_cells;
  for (std::size_t i = 0; i < n; ++i) {
    if (coarsens[i] < 0 && !FromSlots(columns[i])) from_cells.push_back(i);
  }
  const int participant_key = cube.KeyIndex("participant");
  if (!from_cells.empty() && participant_key < 0) {
    throw core::InputError(cube.source +
                           ": the participant bootstrap of groups by columns other than "
                           "condition, snr_db and vowel needs 'participant' as a key column");
  }
  std::vector<std::vector<std::uint32_t>> cells_of(from_cells.empty() ? 0 : trials.participants());
  if (!from_cells.empty()) {
    std::unordered_map<std::string, std::uint32_t> index;
    for (std::uint32_t p = 0; p < trials.participants(); ++p) index[trials.participant(p)] = p;
    for (std::uint32_t c = 0; c < cube.cells.size(); ++c) {
      const auto& cell = cube.cells[c];
      if (!cube.Selected(cell.audio, cell.video)) continue;
      cells_of[index.at(cube.key_values[participant_key][cell.key[participant_key]])].push_back(c);
    }
  }

  std::vector<std::uint32_t> scratch(out.groups * cells, 0), touched;
  const auto add = [&](std::size_t group, int row, int column, std::uint32_t count) {
    const auto cell = static_cast<std::uint32_t>(group * cells + row * labels.responses.size() +
                                                 static_cast<std::size_t>(column));
    if (scratch[cell] == 0) touched.push_back(cell);
    scratch[cell] += count;
  };
  // At most one entry per trial and counted grouping, and per cube cell and other grouping:
  // reserved at once (pages never written are never touched), so the list is never copied.
  out.entries.reserve(static_cast<std::size_t>(cube.stats.trials) * counted.size() +
                      cube.cells.size() * from_cells.size());
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {
    for (std::uint32_t s = 0; s < trials.SlotsOf(p); ++s) {
      if (slot_row[s] < 0) continue;
      const auto responses = trials.Of(p, s);
      for (int k = 0; k < responses.size(); ++k) {
        const int column = labels.column_of[responses[k]];
        for (std::size_t c = 0; c < counted.size(); ++c) {
          if (slot_group[c][s] >= 0) add(slot_group[c][s], slot_row[s], column, 1);
        }
      }
    }
    for (const std::size_t i : from_cells) {
      for (const std::uint32_t c : cells_of[p]) {
        const auto& cell = cube.cells[c];
        const int g = GroupPosition(*groups[i], code_of(i, cell.key));
        if (g < 0) continue;
        add(first_group[i] + g, labels.row_of[cube.StimulusOf(cell.audio, cell.video)],
            labels.column_of[cell.response], static_cast<std::uint32_t>(cell.count));
      }
    }
    out.AddParticipant(scratch, touched);
  }
  return out;
}

}  // namespace plavis::analysis
