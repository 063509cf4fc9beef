#pragma once
// Every participant's answers to every stimulus of a log, in the order of the log: the data of
// the analyses whose unit is the participant (per-participant rates and matrices, the ANOVA,
// per-participant Sumby-Pollack, the participant bootstrap) and of McNemar's pairs.
//
// A "slot" is one stimulus in one visual condition: (condition, SNR, vowel, audio consonant,
// video consonant), whatever the other columns (session, block) say. Memory: 4 bytes per
// participant × slot of the log, plus 1 byte per presentation beyond the third of one slot to
// one participant (repetitions); never a byte per row otherwise.

#include <cstdint>
#include <string>
#include <vector>

namespace plavis::analysis {

class ParticipantTrials {
 public:
  /// One stimulus in one condition. Key ids index LogCube::key_values (condition, snr_db,
  /// vowel: 0 when the log has no such column); labels index LogCube::labels (video -1: none).
  struct Slot {
    std::uint32_t condition = 0, snr = 0, vowel = 0;
    int audio = -1, video = -1;
  };

  /// A participant's presentations of one slot: the responses (label indices) in log order.
  class Responses {
   public:
    int size() const { return count_; }
    bool empty() const { return count_ == 0; }
    int operator[](int i) const {
      return overflow_ ? (*overflow_)[i] : static_cast<int>((inline_ >> (8 * i)) & 0xFF);
    }

   private:
    friend class ParticipantTrials;
    std::uint32_t inline_ = 0;
    const std::vector<std::uint8_t>* overflow_ = nullptr;
    int count_ = 0;
  };

  std::uint32_t participants() const { return static_cast<std::uint32_t>(names_.size()); }
  const std::string& participant(std::uint32_t p) const { return names_[p]; }
  const std::vector<std::string>& names() const { return names_; }
  std::uint32_t slots() const { return static_cast<std::uint32_t>(slots_.size()); }
  const Slot& slot(std::uint32_t s) const { return slots_[s]; }

  Responses Of(std::uint32_t participant, std::uint32_t slot) const {
    Responses r;
    const auto& codes = codes_[participant];
    if (slot >= codes.size()) return r;
    const std::uint32_t code = codes[slot];
    const std::uint32_t top = code >> 24;
    if (top == kOverflow) {
      r.overflow_ = &overflow_[code & 0xFFFFFF];
      r.count_ = static_cast<int>(r.overflow_->size());
    } else {
      r.inline_ = code & 0xFFFFFF;
      r.count_ = static_cast<int>(top);
    }
    return r;
  }
  /// One past the highest slot participant p has presentations of.
  std::uint32_t SlotsOf(std::uint32_t participant) const {
    return static_cast<std::uint32_t>(codes_[participant].size());
  }

  // ---- building (the reader) ----
  std::uint32_t AddParticipant(std::string name);
  std::uint32_t AddSlot(const Slot& slot);
  /// Appends one presentation. Throws InputError if a response index is above 254.
  void Add(std::uint32_t participant, std::uint32_t slot, int response) {
    auto& codes = codes_[participant];
    if (slot >= codes.size()) codes.resize(slot + 1, 0);
    std::uint32_t& code = codes[slot];
    const std::uint32_t top = code >> 24;
    if (top < 3 && response >= 0 && response <= 254) {
      code = ((top + 1) << 24) | (code & 0xFFFFFF) |
             (static_cast<std::uint32_t>(response) << (8 * top));
    } else {
      AddSlowly(code, response);
    }
  }
  /// Renumbers the key ids of every slot: new id = rank[k][old id] for k = condition, snr,
  /// vowel (an empty rank table leaves that key alone).
  void RemapKeys(const std::vector<std::uint32_t>& condition_rank,
                 const std::vector<std::uint32_t>& snr_rank,
                 const std::vector<std::uint32_t>& vowel_rank);
  /// Releases the spare capacity left by growth.
  void ShrinkToFit();

 private:
  // Per participant and slot: 0 = no presentation; otherwise the count in the top byte and up
  // to 3 responses in the low bytes, or the top byte 0xFF and the index of an overflow list.
  static constexpr std::uint32_t kOverflow = 0xFF;
  /// Add past the third presentation (or a bad response index).
  void AddSlowly(std::uint32_t& code, int response);
  std::vector<std::string> names_;
  std::vector<Slot> slots_;
  std::vector<std::vector<std::uint32_t>> codes_;
  std::vector<std::vector<std::uint8_t>> overflow_;
};

}  // namespace plavis::analysis
