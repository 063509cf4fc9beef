#pragma once
// The virtual speaker's voice: French logatomes and sentences synthesised by libespeak-ng
// (docs/STIMULI-AUDIO.md, "The virtual speaker's voice"), with their phoneme segmentation as
// a Praat TextGrid in French SAMPA.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "corpora/labels/textgrid.h"
#include "stimuli/audio/audio.h"

namespace plavis::speaker {

/// Options of the synthesis.
struct SpeechOptions {
  std::string voice = "fr";  ///< espeak-ng voice name (the language's default voice)
  /// Speaking rate in words per minute (espeakRATE, 80-450). 130 wpm, slower than espeak's
  /// 175, is the careful pace of read logatomes in a perception corpus.
  int rate_wpm = 130;
  int pitch = 50;        ///< base pitch 0-100 (espeakPITCH; espeak's default 50)
  int pitch_range = 50;  ///< intonation range 0-100 (espeakRANGE; espeak's default 50)
  /// Digital silence added before and after the synthesised speech, labelled "": the lead-in
  /// and lead-out of a stimulus, and room for the lips' anticipation in the video.
  double lead_silence_s = 0.2;
  double trail_silence_s = 0.2;

  void Check() const;  ///< throws core::InputError naming the bad field
};

/// A synthesised utterance and its labels. Tier "phones": the phonemes in SAMPA and the
/// silences labelled "", covering [0, duration]; tier "words" (SpeakText only): the words as
/// written in the text, between silences "".
struct Utterance {
  stimuli::Audio audio;  ///< mono, 22 050 Hz (espeak-ng's rate)
  corpora::TextGrid labels;
};

/// Synthesises one logatome given in French SAMPA ("aba", "uZu", "a~ba~"), stressed on its
/// last syllable as French is. The phones tier holds exactly the requested phonemes in order.
/// Throws core::InputError for an unknown SAMPA symbol, a phoneme the voice cannot produce
/// (A, H: espeak-ng's French has neither /ɑ/ nor /ɥ/), an empty word or bad options; throws
/// core::Error if espeak-ng fails or produces other phonemes than asked.
Utterance SpeakLogatome(std::string_view sampa, const SpeechOptions& options = {});

/// Synthesises French text (UTF-8; sentences, punctuation as pauses). Phones come from
/// espeak-ng's own pronunciation; words from its word events. Throws core::InputError for an
/// empty text, bad options, or a text whose pronunciation needs a phoneme with no French SAMPA
/// label (e.g. an English word that makes espeak-ng switch language), naming the phoneme.
Utterance SpeakText(std::string_view french_text, const SpeechOptions& options = {});

/// espeak-ng's phoneme input for SAMPA phonemes: "[[a'ba]]" for a b a — the French mnemonics
/// (2 → Y, 9 → W, a~ → A~, e~ → E~, o~ → O~, 9~ → W~, R → r, J → n^), stress mark before the
/// onset of the last vowel. Throws core::InputError for a phoneme espeak-ng's French lacks.
std::string EspeakPhonemeInput(const std::vector<std::string>& sampa);

/// The SAMPA label of an IPA phoneme name as espeak-ng's phoneme events give it (stress,
/// length and espeak's '-' marks ignored): "ʁ" → "R", "ɑ̃" → "a~"; nullopt if there is none.
std::optional<std::string> IpaToSampa(std::string_view ipa);

}  // namespace plavis::speaker
