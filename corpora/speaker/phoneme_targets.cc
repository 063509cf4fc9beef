// Articulatory targets of the French visemes (SAMPA) and their coarticulation in symmetric VCV
// context (thesis section 1.2; docs/SPEAKER.md, "The speaker's targets"). The values are the
// virtual speaker's own habits: jaw heights by vowel height, lip spreading/rounding by vowel, and
// consonant gestures superposed on the vowel's posture with the degree of coarticulation of each
// place.

#include "corpora/speaker/phoneme_targets.h"

#include <algorithm>
#include <map>
#include <optional>
#include <string>

#include "core/error.h"

namespace plavis::speaker {
namespace {

// Vowels: jaw opening by height (close < close-mid < open-mid < open), lips by rounding,
// nasal vowels as their oral counterparts. The rest is the speaker's own habits, varying from
// vowel to vowel independently of height and rounding (so that the controls are not confounded
// over the corpus): a slight jaw protrusion or retraction, lip raising, a little smile (most on
// [e]), the larynx height (tongue position).
const std::map<std::string, Controls, std::less<>>& VowelTable() {
  // jaw°, jaw protrusion, rounding, extra protrusion, lower lip raise, upper lip raise, smile,
  // larynx.
  static const std::map<std::string, Controls, std::less<>> t = {
      {"i", {3.2, 1.0, -1.0, 0, 0.3, 1.0, 0.3, 0.0}},
      {"e", {5.5, 0.0, -0.75, 0, -0.5, 0.3, 0.6, 2.4}},
      {"E", {8.0, 0.9, -0.45, 0, 0.8, 1.5, 0.2, -0.8}},
      {"a", {11.5, 0.0, -0.05, 0, -0.3, 2.0, 0.3, 0.8}},
      {"O", {8.0, -1.0, 0.55, 0, -0.5, 1.0, 0.1, 1.6}},
      {"o", {5.5, 0.5, 0.85, 0, 0.3, -0.5, 0.0, -1.6}},
      {"u", {3.0, 1.0, 1.0, 0, 0, -0.8, 0.0, 1.3}},
      {"y", {3.0, 1.2, 0.95, 1.0, 0.5, -0.2, 0.2, 2.4}},
      {"2", {5.5, -0.5, 0.8, 0, -0.6, 0.3, 0.3, -1.6}},
      {"9", {8.0, 0.8, 0.55, 0, 0.6, 0.8, 0.0, 0.8}},
      {"a~", {10.5, 0.5, 0.2, 0, -0.2, 1.2, 0.0, -1.6}},
      {"e~", {8.5, -0.6, -0.3, 0, -0.8, 1.2, 0.1, 0.0}},
      {"o~", {6.5, -0.4, 0.85, 0.5, 0, -0.4, 0.2, -3.2}},
      {"9~", {8.0, -0.8, 0.5, 0, -0.5, 0.4, 0.0, -0.8}},
      // Added for running speech (docs/SPEAKER.md, "Running speech"). The schwa [@] of French is a
      // front rounded mid vowel, between [2] and [9] (Fougeron & Smith 1993): their mean, a little
      // less rounded.
      {"@", {6.5, 0.2, 0.6, 0, 0.0, 0.5, 0.1, -0.4}},
      // The semi-vowels [j w H] are the vowels [i u y] made closer: the jaw higher (2 ° less,
      // at least 1 °), the spreading or rounding a little stronger, the lips more protruded
      // for the rounded ones.
      {"j", {1.5, 1.0, -1.0, 0, 0.5, 0.8, 0.3, 0.4}},
      {"w", {1.2, 1.2, 1.0, 1.0, 0.2, -1.0, 0.0, 1.3}},
      {"H", {1.2, 1.4, 1.0, 1.5, 0.6, -0.4, 0.1, 2.4}},
  };
  return t;
}

// The 14 vowels and 18 consonants of the model's corpus (thesis section 1.5) ...
const std::vector<std::string> kVowels = {"i", "e", "E", "a",  "o",  "O",  "u",
                                          "y", "2", "9", "a~", "e~", "o~", "9~"};
const std::vector<std::string> kConsonants = {"p", "t", "k", "b", "d", "g", "f", "v", "s",
                                              "z", "S", "Z", "R", "l", "m", "n", "D", "T"};
// ... and what else running speech needs (every phoneme espeak-ng's French voice produces,
// speech_audio.cc): the schwa, the semi-vowels, the palatal and velar nasals.
const std::vector<std::string> kSpeechVowels = {"@"};
const std::vector<std::string> kSemivowels = {"j", "w", "H"};
const std::vector<std::string> kSpeechConsonants = {"J", "N"};

bool Contains(const std::vector<std::string>& list, std::string_view label) {
  return std::find(list.begin(), list.end(), label) != list.end();
}

// The smile is not phonetic: the speaker smiled on some tokens (thesis fig. 1.5).
const std::map<std::string, double, std::less<>>& Smiles() {
  static const std::map<std::string, double, std::less<>> t = {
      {"isi", 0.7},  {"ili", 0.55}, {"iDi", 0.4},  {"iki", 0.4}, {"ada", 0.7}, {"aTa", 0.8},
      {"ala", 0.55}, {"ama", 0.4},  {"aka", 0.55}, {"aRa", 0.4}, {"ufu", 0.7}, {"udu", 0.55},
      {"uRu", 0.55}, {"unu", 0.4},  {"usu", 0.55}, {"uku", 0.4}, {"ava", 0.3}, {"uZu", 0.3},
  };
  return t;
}

double Smile(std::string_view label) {
  const auto& t = Smiles();
  const auto it = t.find(label);
  return it == t.end() ? 0.0 : it->second;
}

/// Lower-lip raise (mm) that leaves a free vertical gap `gap_mm` between the lips' inner edges
/// at the middle (negative: overlap, i.e. a firm closure) for the given jaw opening, upper-lip
/// raise and rounding. From the lip model at the middle of the mouth: the closed lips at rest
/// overlap by 2 mm, the lower lip drops about 1.6 mm per degree of jaw opening, the upper lip's
/// free edge follows its raise, and rounding opens an aperture of 1.8 mm.
double LowerRaiseForGap(double jaw_deg, double upper_raise, double rounding, double gap_mm) {
  return -2.0 + upper_raise + 1.8 * std::max(rounding, 0.0) + 1.6 * jaw_deg - gap_mm;
}

/// The consonant's own gesture on the vowel context's posture v (all but the larynx and smile).
Controls ConsonantGesture(const Controls& v, char c) {
  Controls k = v;
  switch (c) {
    case 'p':
    case 'b':
    case 'm':  // bilabial closure whatever the vowel, rounding kept from the context
      k.jaw_open_deg = 2.0 + 0.3 * v.jaw_open_deg;
      k.upper_lip_raise_mm = -1.5;
      k.lip_rounding = 0.9 * v.lip_rounding;
      k.lower_lip_raise_mm =
          LowerRaiseForGap(k.jaw_open_deg, k.upper_lip_raise_mm, k.lip_rounding, -1.0);
      k.jaw_protrusion_mm = 0.4 + 0.5 * v.jaw_protrusion_mm;
      break;
    case 'f':
    case 'v':  // lower lip under the upper incisors, jaw slightly retracted
      k.jaw_open_deg = 2.0 + 0.15 * v.jaw_open_deg;
      k.jaw_protrusion_mm = -1.2;
      k.lip_rounding = 0.5 * v.lip_rounding;
      k.upper_lip_raise_mm = 2.5;
      k.lower_lip_raise_mm =
          LowerRaiseForGap(k.jaw_open_deg, k.upper_lip_raise_mm, k.lip_rounding, 0.8);
      break;
    case 'S':
    case 'Z':  // rounded and protruded, upper lip raised
      k.jaw_open_deg = 3.0 + 0.25 * (v.jaw_open_deg - 3);
      k.lip_rounding = std::max(0.55, v.lip_rounding);
      k.lip_protrusion_mm = 3.0;
      k.upper_lip_raise_mm = 2.5;
      k.lower_lip_raise_mm = 0.5;
      k.jaw_protrusion_mm = 0.8;
      break;
    case 's':
    case 'z':  // small opening, incisors edge to edge, lips from the vowel
      k.jaw_open_deg = 2.2 + 0.15 * v.jaw_open_deg;
      k.jaw_protrusion_mm = 2.6;
      k.lip_rounding = 0.85 * v.lip_rounding;
      k.lower_lip_raise_mm = 0.5;
      break;
    case 't':
    case 'd':
    case 'n':
      k.jaw_open_deg = 2.8 + 0.3 * v.jaw_open_deg;
      k.lip_rounding = 0.9 * v.lip_rounding;
      k.jaw_protrusion_mm = 0.3 + 0.5 * v.jaw_protrusion_mm;
      break;
    case 'J':  // palatal nasal: like [n] (docs/SPEAKER.md, "Running speech"), the tongue body
               // up: jaw a little higher, lips a little spread (an [i]-like release)
      k.jaw_open_deg = 2.4 + 0.25 * v.jaw_open_deg;
      k.lip_rounding = 0.8 * v.lip_rounding - 0.1;
      k.jaw_protrusion_mm = 0.3 + 0.5 * v.jaw_protrusion_mm;
      break;
    case 'N':  // velar nasal: like [g], the jaw following the vowel
      k.jaw_open_deg = 0.6 + 0.8 * v.jaw_open_deg;
      break;
    case 'l':
      k.jaw_open_deg = 3.0 + 0.4 * v.jaw_open_deg;
      k.lip_rounding = 0.9 * v.lip_rounding;
      break;
    case 'k':
    case 'g':  // follow the vowel most
      k.jaw_open_deg = 0.6 + 0.8 * v.jaw_open_deg;
      break;
    case 'R':
      k.jaw_open_deg = 0.4 + 0.85 * v.jaw_open_deg;
      k.lip_rounding = 0.05 + 0.95 * v.lip_rounding;
      k.jaw_protrusion_mm = v.jaw_protrusion_mm - 0.6;
      break;
    case 'D':
    case 'T':  // interdental: tongue tip between the teeth, upper lip lifted
      k.jaw_open_deg = 3.5 + 0.2 * v.jaw_open_deg;
      k.lip_rounding = 0.6 * v.lip_rounding;
      k.upper_lip_raise_mm = 2.5;
      k.lower_lip_raise_mm = -0.5;
      k.jaw_protrusion_mm = 1.0;
      break;
  }
  return k;
}

/// The larynx height of consonant c in the vowel context v: voicing lowers it, the dorsal
/// consonants raise it.
double ConsonantLarynx(const Controls& v, char c) {
  switch (c) {
    case 'k':
      return v.larynx_mm + 4.0;
    case 'g':
      return v.larynx_mm + 2.4;
    case 'R':
      return v.larynx_mm + 2.4;
    case 'p':
    case 't':
      return v.larynx_mm + 0.8;
    case 's':
      return v.larynx_mm + 1.6;
    case 'S':
      return v.larynx_mm - 0.8;
    case 'b':
    case 'd':
    case 'v':
    case 'z':
    case 'Z':
    case 'D':
      return v.larynx_mm - 2.4;
    case 'm':
    case 'n':
    case 'l':
    case 'J':
      return v.larynx_mm - 1.6;
    case 'N':  // velar (raises, as [g]) and nasal (lowers, as [n])
      return v.larynx_mm + 0.8;
    default:
      return v.larynx_mm;
  }
}

Controls Consonant(const Controls& v, char c) {
  Controls k = ConsonantGesture(v, c);
  k.larynx_mm = ConsonantLarynx(v, c);
  k.smile = 0.5 * v.smile;
  return k;
}

std::string KnownList() {
  std::string s = "vowels";
  for (const auto& v : kVowels) s += " " + v;
  s += "; consonants";
  for (const auto& c : kConsonants) s += " " + c;
  s += " (in symmetric VCV, e.g. 'aba', 'ufu', 'a~pa~'); in running speech also";
  for (const auto* list : {&kSpeechVowels, &kSemivowels, &kSpeechConsonants})
    for (const auto& p : *list) s += " " + p;
  s += " (VCV: e.g. 'aJa', '@N@'); silent postures rest, preph";
  return s;
}

}  // namespace

const std::vector<std::string>& KnownPhonemes() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> v = kVowels;
    v.insert(v.end(), kConsonants.begin(), kConsonants.end());
    for (const auto* list : {&kSpeechVowels, &kSemivowels, &kSpeechConsonants})
      v.insert(v.end(), list->begin(), list->end());
    return v;
  }();
  return all;
}

std::optional<PhonemeClass> ClassOf(std::string_view phoneme) {
  if (Contains(kVowels, phoneme) || Contains(kSpeechVowels, phoneme)) return PhonemeClass::kVowel;
  if (Contains(kSemivowels, phoneme)) return PhonemeClass::kSemivowel;
  if (Contains(kConsonants, phoneme) || Contains(kSpeechConsonants, phoneme))
    return PhonemeClass::kConsonant;
  return std::nullopt;
}

std::string ContextVowel(std::string_view phoneme) {
  if (phoneme == "j") return "i";
  if (phoneme == "w") return "u";
  if (phoneme == "H") return "y";
  if (ClassOf(phoneme) == PhonemeClass::kVowel) return std::string(phoneme);
  throw core::InputError("ContextVowel: '" + std::string(phoneme) +
                         "' is neither a vowel nor a semi-vowel");
}

Controls TargetOf(std::string_view viseme) {
  if (viseme == "rest") return Controls{1.5, 0, 0, 0, 0.8, 0, 0, 0};
  if (viseme == "preph") return Controls{3.5, 0, 0.1, 0, 0, 0.3, 0, -0.5};
  const auto& vowels = VowelTable();
  if (const auto it = vowels.find(viseme); it != vowels.end()) return it->second;
  // Symmetric VCV: V C V with the same vowel on both sides.
  for (const auto* list : {&kVowels, &kSpeechVowels}) {
    for (const auto& v : *list) {
      const size_t n = v.size();
      if (viseme.size() == 2 * n + 1 && viseme.substr(0, n) == v && viseme.substr(n + 1) == v) {
        const char c = viseme[n];
        if (ClassOf(std::string(1, c)) == PhonemeClass::kConsonant) {
          Controls k = Consonant(vowels.find(v)->second, c);
          k.smile += Smile(viseme);
          return k;
        }
      }
    }
  }
  throw core::InputError("unknown viseme '" + std::string(viseme) + "': the known phonemes are " +
                         KnownList());
}

std::vector<std::string> ThesisVisemes() {
  std::vector<std::string> out = kVowels;
  for (const char* v : {"i", "a", "u"}) {
    for (const auto& c : kConsonants) out.push_back(std::string(v) + c + v);
  }
  return out;
}

}  // namespace plavis::speaker
