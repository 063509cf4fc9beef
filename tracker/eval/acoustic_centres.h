#pragma once
// Sampling a trajectory at the acoustic centres of its phonemes (thesis 4.2.2.2: "échantillonnées
// aux centres des réalisations acoustiques des voyelles ... et des consonnes"): the centre of
// each labelled phone (xmin + xmax)/2, taken at the nearest video frame.

#include <string>
#include <string_view>
#include <vector>

#include "corpora/labels/textgrid.h"
#include "tracker/model/trajectory.h"

namespace plavis::tracker {

struct AcousticCentreOptions {
  std::string tier = "phones";  ///< the interval tier of phoneme labels (SAMPA)
  /// How far the video may run beyond the tier's extent on each side (nothing was recorded
  /// there): `plavis speaker record`'s takes film `--lead` (0.25 s) before their WAV starts and
  /// after it ends.
  double max_silent_margin_s = 1.0;
};

/// One phone of the labels, sampled at its acoustic centre.
struct PhoneSample {
  std::string phone;  ///< SAMPA
  bool vowel = false;
  double start_s = 0, end_s = 0, centre_s = 0;
  int frame = 0;  ///< index into the trajectory's frames: the nearest to centre_s
};

/// The phones of `tier` sampled at their centres. Silences ("", "_", "#", "sil", "sp", "pau")
/// are skipped; every other label must be a French SAMPA phoneme (corpora/labels/sampa.h:
/// vowels are IsSampaVowel, the rest, glides included, consonants). Frame k of `trajectory` is
/// at trajectory.frames[k].time_s; the nearest frame to a centre c is round((c − t_0) · fps)
/// (fps = trajectory.FrameRate(); ties to the later frame). Phones whose centre lies outside
/// the trajectory's span (by more than half a frame) are left out.
/// Throws core::InputError naming `source` when the tier is missing or not an interval tier,
/// a label is not a phoneme (its interval number and text), or the tier does not cover the
/// trajectory: [tier.xmin, tier.xmax] must contain [t_0, t_last] (within 1 ms), except for at
/// most max_silent_margin_s on each side.
std::vector<PhoneSample> SampleAcousticCentres(const corpora::TextGrid& grid,
                                               std::string_view source,
                                               const Trajectory& trajectory,
                                               const AcousticCentreOptions& options = {});

/// True for the silence labels skipped above.
bool IsSilenceLabel(std::string_view label);

}  // namespace plavis::tracker
