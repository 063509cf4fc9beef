#pragma once
// Acoustic landmarks of a VCV token, on which the audio of a McGurk stimulus is aligned with
// its video (docs/STIMULI.md, "McGurk alignment").

#include <string>

#include "corpora/labels/textgrid.h"
#include "stimuli/audio/audio.h"

namespace plavis::stimuli {

/// Acoustic landmarks of a VCV (for McGurk alignment), in seconds from the audio's start.
struct VcvLandmarks {
  double first_vowel_onset_s = 0;
  double release_s = 0;  ///< end of the consonant = onset of the second vowel
};
/// From the labels (tier "phones": V C V between optional silences); InputError naming the
/// token when the tier is missing or not V C V.
VcvLandmarks LandmarksFromLabels(const corpora::TextGrid& labels, const std::string& token);
/// From the envelope alone (10 ms RMS frames, 5 ms hop): the consonant is the envelope's
/// deepest minimum between the two vowel maxima; the release is the first frame after it
/// whose level reaches half (−6 dB) of the second vowel's maximum. Returns the release only
/// (first_vowel_onset_s from the first frame reaching half of the first maximum).
VcvLandmarks LandmarksFromEnvelope(const Audio& audio);

}  // namespace plavis::stimuli
