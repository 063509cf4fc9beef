#pragma once
// The virtual speaker's articulation in time: its own coarticulation model (the targets of
// phoneme_targets.cc) timed on phoneme labels and sampled at a video frame rate, so that an
// utterance ([aba], a sentence) has a world's movement to film, to render and to invert.

#include <cstdint>
#include <string>
#include <vector>

#include "corpora/speaker/virtual_speaker.h"

namespace plavis::speaker {

/// A labelled phone: [start_s, end_s) in seconds, SAMPA label ("" or "_" = silence).
struct TimedPhone {
  double start_s = 0;
  double end_s = 0;
  std::string sampa;
};

struct ArticulationOptions {
  double fps = 50;  ///< frames per second (the thesis's tracking rate)
  /// The face leaves the rest posture this long before a silence ends (anticipation of the
  /// first gesture: speakers start moving 100-200 ms before the acoustic onset) and reaches
  /// it again this long after a silence starts. Silences of less than twice this hold the
  /// rest posture only at their centre. At the start and end of the utterance the rest is
  /// held from time 0 / up to the end.
  double rest_lead_s = 0.15;
  /// Bilabials [p b m] hold their closure over this central fraction of the phone (for a
  /// stop the labelled segment is mostly the closure); other consonants and vowels reach
  /// their target at the phone's centre only.
  double closure_hold_fraction = 0.5;
  /// Throws core::InputError naming the parameter at fault and what is expected.
  void Check() const;
};

/// One Controls per frame at t = k / fps, k = 0 … ceil(duration_s · fps) − 1.
///
/// Targets (keyframes): a silence (and any time not covered by a phone) is TargetOf("rest");
/// a vowel is TargetOf(vowel) at its centre; a consonant is TargetOf of its symmetric VCV
/// context with the FOLLOWING vowel (anticipatory coarticulation, which dominates in French
/// for the lips: a consonant before [u] is already rounded, Benguerel & Cowan 1974), or the
/// preceding vowel before a silence, or [9] (the French schwa-like vowel) between silences;
/// the VCV target carries the consonant's own coarticulation (bilabial closure, labiodental
/// lower lip, [S Z] rounding). Between keyframes each control follows a minimum-jerk profile
/// c0 + (c1 − c0)(10τ³ − 15τ⁴ + 6τ⁵) (Flash & Hogan 1985): continuous with zero velocity at
/// the keyframes, and within the range of its two targets, so within the controls' ranges.
///
/// Throws InputError (naming the phone by its index and label) for an unknown label, a
/// phone with end ≤ start, phones that overlap or are out of order, a phone outside
/// [0, duration_s], duration_s ≤ 0, or bad options.
std::vector<Controls> ControlTrack(const std::vector<TimedPhone>& phones, double duration_s,
                                   const ArticulationOptions& options = {});

/// The world's geometry of every frame: speaker.Articulate(controls[k], token_seed), the same
/// token (its small deviations from the targets) for the whole utterance.
std::vector<Posture> ArticulateTrack(const VirtualSpeaker& speaker,
                                     const std::vector<Controls>& controls,
                                     std::uint64_t token_seed);

}  // namespace plavis::speaker
