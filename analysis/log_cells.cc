#include "analysis/log_cells.h"

namespace plavis::analysis {

CellIndex::CellIndex(std::size_t n_keys, std::size_t n_labels, int snr_key, int vowel_key)
    : codable_(n_keys <= 4 && n_labels < 63), snr_key_(snr_key), vowel_key_(vowel_key) {}

void CellIndex::AddCell(const std::vector<std::uint32_t>& key, int audio, int video, int response,
                        LogCube& cube) {
  cube.cells.push_back({key, audio, video, response, 0, 0, 0});
  ParticipantTrials::Slot slot;
  slot.condition = key[0];
  slot.snr = snr_key_ >= 0 ? key[snr_key_] : 0;
  slot.vowel = vowel_key_ >= 0 ? key[vowel_key_] : 0;
  slot.audio = audio;
  slot.video = video;
  const std::uint32_t parts[5] = {slot.condition, slot.snr, slot.vowel,
                                  static_cast<std::uint32_t>(slot.audio),
                                  static_cast<std::uint32_t>(slot.video)};
  const std::string slot_key(reinterpret_cast<const char*>(parts), sizeof(parts));
  const auto [it, inserted] = slot_index_.try_emplace(slot_key, cube.trials.slots());
  if (inserted) cube.trials.AddSlot(slot);
  cell_slot_.push_back(it->second);
}

}  // namespace plavis::analysis
