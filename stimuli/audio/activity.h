#pragma once
// The active part of a speech signal, over which its power is measured for the SNR: from
// phoneme labels, or an energy-based detector when there are none (docs/STIMULI-AUDIO.md).

#include <cstdint>
#include <string_view>
#include <vector>

#include "corpora/labels/textgrid.h"
#include "stimuli/audio/audio.h"

namespace plavis::stimuli {

/// A run of samples [begin, end) of a signal.
struct Segment {
  std::int64_t begin = 0;
  std::int64_t end = 0;

  std::int64_t size() const { return end - begin; }
  bool operator==(const Segment&) const = default;
};

/// True for the labels that mark silence or a pause rather than speech: "", "_", "#", "sil",
/// "<p:>", "sp" (blanks around the label ignored; "sil" and "sp" in any case). These cover
/// Praat's empty intervals, SAMPA pause symbols, WebMAUS's "<p:>" and HTK's "sil"/"sp".
bool IsSilenceLabel(std::string_view text);

/// The active segments of a signal of `sample_rate` Hz from an interval tier: the intervals
/// whose label is not silence, converted to samples by rounding the times (round(t·rate)),
/// adjacent ones merged, clipped to [0, total_samples). Point tiers are refused (InputError).
std::vector<Segment> ActiveFromLabels(const corpora::Tier& tier, int sample_rate,
                                      std::int64_t total_samples);

/// Options of the energy detector used when there are no labels.
struct ActivityOptions {
  double frame_s = 0.010;  ///< non-overlapping analysis frames of 10 ms
  /// A frame is active if its mean power is within this many dB of the loudest frame's: 35 dB
  /// keeps weak consonants (voiced fricatives and closures of a VCV lie 20-30 dB below its
  /// vowels) and drops the silences of a clean recording (> 40 dB below).
  double threshold_db = 35;
  /// Frames kept active after the last active one (ITU-T P.56 uses a 200 ms hangover), so
  /// that short low-energy stretches inside speech (a plosive's closure) count as speech.
  double hangover_s = 0.200;

  void Check() const;  ///< throws core::InputError naming the bad field
};

/// Energy-based detection: frames of `frame_s` (the last, partial frame included), active when
/// 10 log10(P_frame / P_loudest) >= -threshold_db, each active frame extended by the hangover
/// to the right; merged into segments. Throws core::InputError if the signal is silent.
std::vector<Segment> DetectActive(const Audio& speech, const ActivityOptions& options = {});

}  // namespace plavis::stimuli
