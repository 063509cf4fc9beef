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

  // Group keys: one integer per `by` column, ordered as the values are.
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
  std::map<std::vector<int>, PairedComparison> groups;
  for (const StimulusSlots& m : matched) {
    const ParticipantTrials::Slot& s = *m.slot;
    const bool mcgurk = s.video >= 0 && s.video != s.audio;
    if (options.trials == PairedTrials::kMcGurk ? !mcgurk : !cube.Selected(s.audio, s.video)) {
      continue;
    }
    const int success =
        options.trials == PairedTrials::kMcGurk ? s.audio : cube.StimulusOf(s.audio, s.video);
    for (std::uint32_t p = 0; p < trials.participants(); ++p) {
      const auto ra = m.a >= 0 ? trials.Of(p, m.a) : ParticipantTrials::Responses();
      const auto rb = m.b >= 0 ? trials.Of(p, m.b) : ParticipantTrials::Responses();
      if (ra.empty() && rb.empty()) continue;
      PairedTable& t = groups[key_of(p, s)].table;
      const int n = std::min(ra.size(), rb.size());
      for (int k = 0; k < n; ++k) {
        const bool xa = ra[k] == success, xb = rb[k] == success;
        (xa ? (xb ? t.a : t.b) : (xb ? t.c : t.d)) += 1;
      }
      t.unpaired_a += ra.size() - n;
      t.unpaired_b += rb.size() - n;
    }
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
