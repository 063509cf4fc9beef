#include "corpora/labels/sampa.h"

#include <array>

#include "core/error.h"

namespace plavis::corpora {
namespace {

// docs/STIMULI-AUDIO.md ("SAMPA") and corpora/data/consonants-fr.tsv. Two-character symbols are
// listed first so that the longest match wins in SplitSampa.
constexpr std::array<std::string_view, 4> kNasalVowels = {"a~", "e~", "o~", "9~"};
constexpr std::array<std::string_view, 12> kOralVowels = {"a", "e", "E", "i", "o", "O",
                                                          "u", "y", "2", "9", "@", "A"};
constexpr std::array<std::string_view, 23> kConsonants = {"p", "b", "t", "d", "k", "g", "f", "v",
                                                          "s", "z", "S", "Z", "m", "n", "J", "N",
                                                          "l", "R", "j", "w", "H", "T", "D"};

template <std::size_t N>
bool Contains(const std::array<std::string_view, N>& list, std::string_view symbol) {
  for (const std::string_view entry : list) {
    if (entry == symbol) return true;
  }
  return false;
}

}  // namespace

bool IsSampaVowel(std::string_view symbol) {
  return Contains(kNasalVowels, symbol) || Contains(kOralVowels, symbol);
}

bool IsSampaPhoneme(std::string_view symbol) {
  return IsSampaVowel(symbol) || Contains(kConsonants, symbol);
}

std::vector<std::string> SplitSampa(std::string_view word) {
  std::vector<std::string> phonemes;
  std::size_t i = 0;
  while (i < word.size()) {
    if (word[i] == ' ' || word[i] == '\t') {
      ++i;
      continue;
    }
    if (i + 1 < word.size() && IsSampaPhoneme(word.substr(i, 2))) {
      phonemes.emplace_back(word.substr(i, 2));
      i += 2;
    } else if (IsSampaPhoneme(word.substr(i, 1))) {
      phonemes.emplace_back(word.substr(i, 1));
      i += 1;
    } else {
      // Show the whole UTF-8 character, not one byte of it.
      std::size_t length = 1;
      while (i + length < word.size() &&
             (static_cast<unsigned char>(word[i + length]) & 0xC0) == 0x80) {
        ++length;
      }
      throw core::InputError("SAMPA word '" + std::string(word) + "': unknown symbol '" +
                             std::string(word.substr(i, length)) + "' at position " +
                             std::to_string(i + 1) +
                             " (expected French SAMPA: a e E i o O u y 2 9 @ a~ e~ o~ 9~ "
                             "p b t d k g f v s z S Z m n J N l R j w H T D)");
    }
  }
  return phonemes;
}

}  // namespace plavis::corpora
