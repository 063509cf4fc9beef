#include "analysis/participant_trials.h"

#include "core/error.h"

namespace plavis::analysis {

std::uint32_t ParticipantTrials::AddParticipant(std::string name) {
  names_.push_back(std::move(name));
  codes_.emplace_back();
  codes_.back().reserve(slots_.size());
  return static_cast<std::uint32_t>(names_.size() - 1);
}

std::uint32_t ParticipantTrials::AddSlot(const Slot& slot) {
  slots_.push_back(slot);
  return static_cast<std::uint32_t>(slots_.size() - 1);
}

void ParticipantTrials::AddSlowly(std::uint32_t& code, int response) {
  if (response < 0 || response > 254) {
    throw core::InputError("response label index " + std::to_string(response) +
                           ": an inventory of at most 255 labels is supported");
  }
  const std::uint32_t top = code >> 24;
  if (top == kOverflow) {
    overflow_[code & 0xFFFFFF].push_back(static_cast<std::uint8_t>(response));
    return;
  }
  if (overflow_.size() >= 0xFFFFFF) {
    throw core::InputError("more than 16.7 million repeated stimulus presentations");
  }
  std::vector<std::uint8_t> list = {
      static_cast<std::uint8_t>(code & 0xFF), static_cast<std::uint8_t>((code >> 8) & 0xFF),
      static_cast<std::uint8_t>((code >> 16) & 0xFF), static_cast<std::uint8_t>(response)};
  code = (kOverflow << 24) | static_cast<std::uint32_t>(overflow_.size());
  overflow_.push_back(std::move(list));
}

void ParticipantTrials::RemapKeys(const std::vector<std::uint32_t>& condition_rank,
                                  const std::vector<std::uint32_t>& snr_rank,
                                  const std::vector<std::uint32_t>& vowel_rank) {
  for (Slot& s : slots_) {
    if (!condition_rank.empty()) s.condition = condition_rank[s.condition];
    if (!snr_rank.empty()) s.snr = snr_rank[s.snr];
    if (!vowel_rank.empty()) s.vowel = vowel_rank[s.vowel];
  }
}

void ParticipantTrials::ShrinkToFit() {
  for (auto& c : codes_) c.shrink_to_fit();
}

}  // namespace plavis::analysis
