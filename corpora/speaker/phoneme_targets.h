#pragma once
// Articulatory targets of the French visemes (SAMPA) and their coarticulation in symmetric VCV
// context (thesis section 1.2; docs/SPEAKER.md, "The speaker's targets"), and the phonemes the
// virtual speaker knows.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "corpora/speaker/controls.h"

namespace plavis::speaker {

/// The articulatory target of a viseme: a vowel ("a", "e~"), a VCV ("ibi", "ufu"), "rest" or
/// "preph" (SAMPA labels; thesis section 1.2, docs/SPEAKER.md). Throws InputError for an unknown
/// phoneme.
Controls TargetOf(std::string_view viseme);

/// The 68 visemes of the model build (14 vowels and 54 VCV consonants, mostly in the contexts
/// i, a, u; thesis section 1.5): the 14 vowels, then the 18 consonants in [iCi], [aCa], [uCu].
std::vector<std::string> ThesisVisemes();

/// The phonemes TargetOf knows (SAMPA): the 14 vowels and the 18 consonants of the corpus,
/// then those of running speech: the schwa @, the semi-vowels j w H, the nasals J N (added).
const std::vector<std::string>& KnownPhonemes();

/// How the articulation treats a phoneme in time (utterance.h): vowels (with the schwa) and
/// semi-vowels reach their own target; consonants the target of their VCV context.
enum class PhonemeClass { kVowel, kSemivowel, kConsonant };
/// The class of a phoneme of KnownPhonemes(); nullopt for anything else.
std::optional<PhonemeClass> ClassOf(std::string_view phoneme);
/// The vowel whose context a vowel or semi-vowel gives a neighbouring consonant: itself for a
/// vowel, i u y for j w H (the semi-vowel's vowel). Throws InputError otherwise.
std::string ContextVowel(std::string_view phoneme);

}  // namespace plavis::speaker
