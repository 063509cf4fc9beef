#include "analysis/pairing.h"

#include <algorithm>
#include <map>

#include "core/error.h"

namespace plavis::analysis {

namespace {

const std::vector<std::string> kPairColumns = {"participant", "snr_db", "vowel", "audio_consonant",
                                               "video_consonant"};

std::uint32_t ConditionIndex(const LogCube& cube, const std::string& condition) {
  const auto& values = cube.key_values[0];
  const auto it = std::find(values.begin(), values.end(), condition);
  if (it == values.end()) {
    std::string have;
    for (const auto& v : values) have += (have.empty() ? "" : ", ") + v;
    throw core::InputError(cube.source + ": no condition '" + condition +
                           "' in the log (conditions: " + have + ")");
  }
  return static_cast<std::uint32_t>(it - values.begin());
}

/// The slots of conditions A and B for each stimulus (snr, vowel, audio, video).
struct StimulusSlots {
  int a = -1, b = -1;
  const ParticipantTrials::Slot* slot = nullptr;
};

std::vector<StimulusSlots> MatchSlots(const ParticipantTrials& trials, std::uint32_t a,
                                      std::uint32_t b) {
  std::map<std::tuple<std::uint32_t, std::uint32_t, int, int>, StimulusSlots> by_stimulus;
  for (std::uint32_t s = 0; s < trials.slots(); ++s) {
    const auto& slot = trials.slot(s);
    if (slot.condition != a && slot.condition != b) continue;
    StimulusSlots& m = by_stimulus[{slot.snr, slot.vowel, slot.audio, slot.video}];
    (slot.condition == a ? m.a : m.b) = static_cast<int>(s);
    m.slot = &slot;
  }
  std::vector<StimulusSlots> out;
  for (const auto& [key, m] : by_stimulus) out.push_back(m);
  return out;
}

}  // namespace

void PairingOptions::Check(const std::string& option) const {
  for (const auto& column : by) {
    if (std::find(kPairColumns.begin(), kPairColumns.end(), column) == kPairColumns.end()) {
      throw core::InputError(option + ": cannot split pairs by '" + column +
                             "' (expected participant, snr_db, vowel, audio_consonant or "
                             "video_consonant: the columns both trials of a pair share)");
    }
  }
}

std::vector<PairedComparison> PairConditions(const LogCube& cube, const std::string& a,
                                             const std::string& b, const PairingOptions& options) {
  options.Check("--by");
  const std::uint32_t ia = ConditionIndex(cube, a), ib = ConditionIndex(cube, b);
  if (ia == ib) throw core::InputError("McNemar: condition '" + a + "' compared with itself");
  const ParticipantTrials& trials = cube.trials;
  const std::vector<StimulusSlots> matched = MatchSlots(trials, ia, ib);

  // Group keys: one integer per `by` column, ordered as the values are. The stimulus's part
  // of a key is looked up once per stimulus; a participant column adds the participant.
  const auto by_participant =
      std::find(options.by.begin(), options.by.end(), "participant") != options.by.end();
  const auto key_of = [&](std::uint32_t p, const ParticipantTrials::Slot& s) {
    std::vector<int> key;
    for (const auto& column : options.by) {
      if (column == "participant") key.push_back(static_cast<int>(p));
      if (column == "snr_db") key.push_back(static_cast<int>(s.snr));
      if (column == "vowel") key.push_back(static_cast<int>(s.vowel));
      if (column == "audio_consonant") key.push_back(s.audio);
      if (column == "video_consonant") key.push_back(s.video);
    }
    return key;
  };
  std::map<std::vector<int>, std::size_t> stimulus_groups;  // key without the participant
  std::vector<std::size_t> group_of(matched.size());
  for (std::size_t m = 0; m < matched.size(); ++m) {
    group_of[m] =
        stimulus_groups.emplace(key_of(0, *matched[m].slot), stimulus_groups.size()).first->second;
  }
  const std::size_t per_participant = by_participant ? trials.participants() : 1;
  std::vector<PairedTable> tables(stimulus_groups.size() * per_participant);
  std::vector<bool> used(tables.size(), false);
  // The stimuli of the pairing and what a success is for each.
  std::vector<std::size_t> paired;
  std::vector<int> success(matched.size(), -1);
  for (std::size_t i = 0; i < matched.size(); ++i) {
    const ParticipantTrials::Slot& s = *matched[i].slot;
    const bool mcgurk = s.video >= 0 && s.video != s.audio;
    if (options.trials == PairedTrials::kMcGurk ? !mcgurk : !cube.Selected(s.audio, s.video)) {
      continue;
    }
    paired.push_back(i);
    success[i] =
        options.trials == PairedTrials::kMcGurk ? s.audio : cube.StimulusOf(s.audio, s.video);
  }
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {  // one participant's data at a time
    for (const std::size_t i : paired) {
      const StimulusSlots& m = matched[i];
      const auto ra = m.a >= 0 ? trials.Of(p, m.a) : ParticipantTrials::Responses();
      const auto rb = m.b >= 0 ? trials.Of(p, m.b) : ParticipantTrials::Responses();
      if (ra.empty() && rb.empty()) continue;
      const std::size_t g = group_of[i] * per_participant + (by_participant ? p : 0);
      used[g] = true;
      PairedTable& t = tables[g];
      const int n = std::min(ra.size(), rb.size());
      for (int k = 0; k < n; ++k) {
        const bool xa = ra[k] == success[i], xb = rb[k] == success[i];
        (xa ? (xb ? t.a : t.b) : (xb ? t.c : t.d)) += 1;
      }
      t.unpaired_a += ra.size() - n;
      t.unpaired_b += rb.size() - n;
    }
  }
  // The groups with presentations, in the order of their keys.
  std::map<std::vector<int>, PairedComparison> groups;
  std::vector<const std::vector<int>*> stimulus_key(stimulus_groups.size());
  for (const auto& [key, index] : stimulus_groups) stimulus_key[index] = &key;
  const auto participant_column = static_cast<std::size_t>(
      std::find(options.by.begin(), options.by.end(), "participant") - options.by.begin());
  for (std::size_t g = 0; g < tables.size(); ++g) {
    if (!used[g]) continue;
    std::vector<int> key = *stimulus_key[g / per_participant];
    if (by_participant) key[participant_column] = static_cast<int>(g % per_participant);
    groups[key].table = tables[g];
  }

  const auto value_of = [&](const std::string& column, int id) {
    if (column == "participant") return trials.participant(static_cast<std::uint32_t>(id));
    if (column == "snr_db" || column == "vowel") {
      const int k = cube.KeyIndex(column);
      return k < 0 ? std::string() : cube.key_values[k][id];
    }
    return id < 0 ? std::string() : cube.labels[id];
  };
  std::vector<PairedComparison> out;
  for (auto& [key, g] : groups) {
    for (std::size_t i = 0; i < key.size(); ++i)
      g.values.push_back(value_of(options.by[i], key[i]));
    g.test = McNemar(g.table.b, g.table.c);
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace plavis::analysis
