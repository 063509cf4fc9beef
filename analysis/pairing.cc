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

namespace {

/// Group keys: one integer per `by` column, ordered as the values are. The stimulus's part of
/// a key is looked up once per stimulus; a participant column adds the participant.
std::vector<int> PairKey(const std::vector<std::string>& by, std::uint32_t p,
                         const ParticipantTrials::Slot& s) {
  std::vector<int> key;
  for (const auto& column : by) {
    if (column == "participant") key.push_back(static_cast<int>(p));
    if (column == "snr_db") key.push_back(static_cast<int>(s.snr));
    if (column == "vowel") key.push_back(static_cast<int>(s.vowel));
    if (column == "audio_consonant") key.push_back(s.audio);
    if (column == "video_consonant") key.push_back(s.video);
  }
  return key;
}

/// The tables of the pairing, per stimulus group (the key without the participant) and, with
/// a participant column, per participant; `used` marks those with presentations.
struct PairTables {
  std::map<std::vector<int>, std::size_t> stimulus_groups;
  std::vector<std::size_t> group_of;  ///< per matched stimulus
  std::size_t per_participant = 1;
  std::vector<PairedTable> tables;
  std::vector<bool> used;
};

PairTables LayOutTables(const ParticipantTrials& trials, const std::vector<StimulusSlots>& matched,
                        const PairingOptions& options, bool by_participant) {
  PairTables out;
  out.group_of.resize(matched.size());
  for (std::size_t m = 0; m < matched.size(); ++m) {
    out.group_of[m] =
        out.stimulus_groups
            .emplace(PairKey(options.by, 0, *matched[m].slot), out.stimulus_groups.size())
            .first->second;
  }
  out.per_participant = by_participant ? trials.participants() : 1;
  out.tables.resize(out.stimulus_groups.size() * out.per_participant);
  out.used.assign(out.tables.size(), false);
  return out;
}

/// The stimuli of the pairing and what a success is for each (-1: not paired): the McGurk
/// trials and their audio consonant, or the selection's trials and their stimulus.
std::vector<int> SuccessLabels(const LogCube& cube, const std::vector<StimulusSlots>& matched,
                               PairedTrials kind) {
  std::vector<int> success(matched.size(), -1);
  for (std::size_t i = 0; i < matched.size(); ++i) {
    const ParticipantTrials::Slot& s = *matched[i].slot;
    const bool mcgurk = s.video >= 0 && s.video != s.audio;
    if (kind == PairedTrials::kMcGurk ? !mcgurk : !cube.Selected(s.audio, s.video)) continue;
    success[i] = kind == PairedTrials::kMcGurk ? s.audio : cube.StimulusOf(s.audio, s.video);
  }
  return success;
}

/// Pairs each participant's presentations of a stimulus in A and in B in log order.
void CountPairs(const ParticipantTrials& trials, const std::vector<StimulusSlots>& matched,
                const std::vector<int>& success, bool by_participant, PairTables& t) {
  std::vector<std::size_t> paired;
  for (std::size_t i = 0; i < matched.size(); ++i) {
    if (success[i] >= 0) paired.push_back(i);
  }
  for (std::uint32_t p = 0; p < trials.participants(); ++p) {  // one participant's data at a time
    for (const std::size_t i : paired) {
      const StimulusSlots& m = matched[i];
      const auto ra = m.a >= 0 ? trials.Of(p, m.a) : ParticipantTrials::Responses();
      const auto rb = m.b >= 0 ? trials.Of(p, m.b) : ParticipantTrials::Responses();
      if (ra.empty() && rb.empty()) continue;
      const std::size_t g = t.group_of[i] * t.per_participant + (by_participant ? p : 0);
      t.used[g] = true;
      PairedTable& table = t.tables[g];
      const int n = std::min(ra.size(), rb.size());
      for (int k = 0; k < n; ++k) {
        const bool xa = ra[k] == success[i], xb = rb[k] == success[i];
        (xa ? (xb ? table.a : table.b) : (xb ? table.c : table.d)) += 1;
      }
      table.unpaired_a += ra.size() - n;
      table.unpaired_b += rb.size() - n;
    }
  }
}

/// The groups with presentations, in the order of their keys, with their values as written in
/// the log and their McNemar test.
std::vector<PairedComparison> ComparisonsOf(const LogCube& cube, const PairTables& t,
                                            const PairingOptions& options, bool by_participant) {
  std::map<std::vector<int>, PairedComparison> groups;
  std::vector<const std::vector<int>*> stimulus_key(t.stimulus_groups.size());
  for (const auto& [key, index] : t.stimulus_groups) stimulus_key[index] = &key;
  const auto participant_column = static_cast<std::size_t>(
      std::find(options.by.begin(), options.by.end(), "participant") - options.by.begin());
  for (std::size_t g = 0; g < t.tables.size(); ++g) {
    if (!t.used[g]) continue;
    std::vector<int> key = *stimulus_key[g / t.per_participant];
    if (by_participant) key[participant_column] = static_cast<int>(g % t.per_participant);
    groups[key].table = t.tables[g];
  }
  const auto value_of = [&](const std::string& column, int id) {
    if (column == "participant") return cube.trials.participant(static_cast<std::uint32_t>(id));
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

}  // namespace

std::vector<PairedComparison> PairConditions(const LogCube& cube, const std::string& a,
                                             const std::string& b, const PairingOptions& options) {
  options.Check("--by");
  const std::uint32_t ia = ConditionIndex(cube, a), ib = ConditionIndex(cube, b);
  if (ia == ib) throw core::InputError("McNemar: condition '" + a + "' compared with itself");
  const std::vector<StimulusSlots> matched = MatchSlots(cube.trials, ia, ib);
  const bool by_participant =
      std::find(options.by.begin(), options.by.end(), "participant") != options.by.end();
  PairTables tables = LayOutTables(cube.trials, matched, options, by_participant);
  const std::vector<int> success = SuccessLabels(cube, matched, options.trials);
  CountPairs(cube.trials, matched, success, by_participant, tables);
  return ComparisonsOf(cube, tables, options, by_participant);
}

}  // namespace plavis::analysis
