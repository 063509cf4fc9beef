#include "analysis/participants.h"

#include <algorithm>
#include <map>
#include <unordered_map>

#include "core/error.h"

namespace plavis::analysis {

std::vector<ParticipantRate> ParticipantRates(const LogCube& cube) {
  const ParticipantTrials& trials = cube.trials;
  std::vector<ParticipantRate> out;
  std::map<std::pair<std::uint32_t, std::uint32_t>, ParticipantRate> cells;  // (condition, snr)
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {
    cells.clear();
    for (std::uint32_t s = 0; s < trials.SlotsOf(p); ++s) {
      const auto responses = trials.Of(p, s);
      if (responses.empty()) continue;
      const ParticipantTrials::Slot& slot = trials.slot(s);
      if (!cube.Selected(slot.audio, slot.video)) continue;
      const int stimulus = cube.StimulusOf(slot.audio, slot.video);
      ParticipantRate& rate = cells[{slot.condition, slot.snr}];
      rate.participant = p;
      rate.condition = slot.condition;
      rate.snr = slot.snr;
      rate.n += responses.size();
      for (int i = 0; i < responses.size(); ++i) rate.correct += responses[i] == stimulus;
    }
    for (const auto& [key, rate] : cells) out.push_back(rate);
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

ClusteredCounts ClusteredCountsOf(const LogCube& cube, const SharedLabels& labels,
                                  const std::vector<std::vector<std::string>>& columns,
                                  const std::vector<const std::vector<Group>*>& groups) {
  ClusteredCounts out;
  out.stimuli = labels.stimuli;
  out.responses = labels.responses;
  const std::size_t cells = labels.stimuli.size() * labels.responses.size();
  std::vector<std::size_t> first_group;  // per grouping, its first group in `out`
  std::vector<std::vector<int>> dims(columns.size());
  bool need_cells = false;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    first_group.push_back(out.groups);
    out.groups += groups[i]->size();
    for (const auto& c : columns[i]) {
      if (c == "participant") {
        throw core::InputError(
            "participant bootstrap: a grouping by participant has one "
            "participant per group");
      }
      dims[i].push_back(cube.KeyIndex(c));
    }
    need_cells = need_cells || !FromSlots(columns[i]);
  }
  const int participant_key = cube.KeyIndex("participant");
  if (need_cells && participant_key < 0) {
    throw core::InputError(cube.source +
                           ": the participant bootstrap of groups by columns other than "
                           "condition, snr_db and vowel needs 'participant' as a key column");
  }
  const auto code_of = [&](std::size_t i, const std::vector<std::uint32_t>& key) {
    std::uint64_t code = 0;
    for (const int k : dims[i]) code = code * cube.key_values[k].size() + key[k];
    return code;
  };
  // Cube cells per participant (for the groupings the slots cannot give).
  const ParticipantTrials& trials = cube.trials;
  std::vector<std::vector<std::uint32_t>> cells_of(need_cells ? trials.participants() : 0);
  if (need_cells) {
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
  static const std::vector<std::uint32_t> kNoCells;
  std::vector<std::uint32_t> key(cube.key_columns.size(), 0);
  const int snr_key = cube.KeyIndex("snr_db"), vowel_key = cube.KeyIndex("vowel");
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {
    for (std::uint32_t s = 0; s < trials.SlotsOf(p); ++s) {
      const auto responses = trials.Of(p, s);
      if (responses.empty()) continue;
      const ParticipantTrials::Slot& slot = trials.slot(s);
      if (!cube.Selected(slot.audio, slot.video)) continue;
      key[0] = slot.condition;
      if (snr_key >= 0) key[snr_key] = slot.snr;
      if (vowel_key >= 0) key[vowel_key] = slot.vowel;
      const int row = labels.row_of[cube.StimulusOf(slot.audio, slot.video)];
      for (std::size_t i = 0; i < columns.size(); ++i) {
        if (!FromSlots(columns[i])) continue;
        const int g = GroupPosition(*groups[i], code_of(i, key));
        if (g < 0) continue;
        for (int k = 0; k < responses.size(); ++k) {
          add(first_group[i] + g, row, labels.column_of[responses[k]], 1);
        }
      }
    }
    for (const std::uint32_t c : need_cells ? cells_of[p] : kNoCells) {
      const auto& cell = cube.cells[c];
      for (std::size_t i = 0; i < columns.size(); ++i) {
        if (FromSlots(columns[i])) continue;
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
