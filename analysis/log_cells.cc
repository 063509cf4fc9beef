#include "analysis/log_cells.h"

namespace plavis::analysis {

CellIndex::CellIndex(std::size_t n_keys, std::size_t n_labels, int snr_key, int vowel_key)
    : codable_(n_keys <= 4 && n_labels < 63), snr_key_(snr_key), vowel_key_(vowel_key) {}

std::uint32_t CellIndex::Find(const std::vector<std::uint32_t>& key, int audio, int video,
                              int response, LogCube& cube) {
  // Packed key: the key ids then audio, video, response, as raw bytes.
  bool small = codable_;
  std::uint64_t code = 0;
  for (std::size_t k = 0; small && k < key.size(); ++k) {
    small = key[k] < 1024;
    code = (code << 10) | key[k];
  }
  if (small) {
    code = (((code << 6 | static_cast<std::uint64_t>(audio)) << 6 |
             static_cast<std::uint64_t>(video + 1))
            << 6) |
           static_cast<std::uint64_t>(response);
    bool inserted;
    const std::uint32_t id =
        code_index_.Find(code, static_cast<std::uint32_t>(cube.cells.size()), &inserted);
    if (inserted) AddCell(key, audio, video, response, cube);
    return id;
  }
  packed_.assign(reinterpret_cast<const char*>(key.data()), key.size() * sizeof(std::uint32_t));
  const int tail[3] = {audio, video, response};
  packed_.append(reinterpret_cast<const char*>(tail), sizeof(tail));
  const auto [it, inserted] =
      string_index_.try_emplace(packed_, static_cast<std::uint32_t>(cube.cells.size()));
  if (inserted) AddCell(key, audio, video, response, cube);
  return it->second;
}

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
