#pragma once
// French SAMPA phoneme labels, the project's (docs/STIMULI-AUDIO.md, "SAMPA"; the thesis writes
// IPA): `Z` = ʒ, `S` = ʃ, `R` = ʁ, `2` = ø, `9` = œ, `E` = ɛ, `O` = ɔ, and the nasal vowels
// `a~ e~ o~ 9~`.

#include <string>
#include <string_view>
#include <vector>

namespace plavis::corpora {

/// True if `symbol` is one French SAMPA phoneme known to plavis: the vowels
/// a e E i o O u y 2 9 @ a~ e~ o~ 9~, the consonants p b t d k g f v s z S Z m n J N l R, the
/// glides j w H, and the dental fricatives T D of the viseme corpus (consonants-fr.tsv).
bool IsSampaPhoneme(std::string_view symbol);

/// True for the vowels of the list above (oral, nasal and schwa).
bool IsSampaVowel(std::string_view symbol);

/// Splits a word written in SAMPA without separators into its phonemes, longest symbol first
/// ("aZa" → a Z a, "a~ba~" → a~ b a~). Blanks between symbols are allowed and ignored. Throws
/// core::InputError naming the word, the position and the unknown symbol.
std::vector<std::string> SplitSampa(std::string_view word);

}  // namespace plavis::corpora
