#pragma once
// The SNR a listener gets from a stimulus file: what the delivery path (resampling to the
// player's rate, lossy coding, decoding) does to each component of a mixture made by MixAtSnr.
// The mixture and its clean speech are each sent through the same path (stimuli/av's
// WriteStimulus + DecodeBack, and DeliveredAudio); the delivered noise is their difference.

#include "stimuli/audio/audio.h"
#include "stimuli/audio/mix.h"

namespace plavis::stimuli {

/// What MeasureDeliveredSnr found. Power changes are 10 log10(delivered / in the mixture) of
/// the same stretch of time, so that the SNR's definition (docs/STIMULI-AUDIO.md: P_speech over the
/// active samples, P_noise over the whole noise before the fade) is kept: the fade and the noise's
/// own sampling fluctuations cancel in the ratio.
struct DeliveredSnr {
  /// Mix::achieved_snr_db + speech_change_db − noise_change_db.
  double snr_db = 0;
  /// Delivered clean speech over the mixture's active segments against Mix::speech_part there.
  double speech_change_db = 0;
  /// Delivered noise (delivered mixture − delivered clean speech) over the whole timeline
  /// against the mixture's noise as written (Mix::mixture − Mix::speech_part: the faded noise
  /// and the quantisation error) over the same timeline.
  double noise_change_db = 0;
};

/// Measures the delivered SNR of `mix`. `delivered_mixture` is the decoded file's audio and
/// `delivered_speech` Mix::speech_part sent through the same path, both mono, from the
/// timeline's time 0 (the first video frame), at the same rate (any: times are mapped, sample
/// i of the mixture at i / mix rate, segment ends rounded to the nearest delivered sample).
/// Samples after the mixture's end (padding, the decoder's last frame) are not counted.
/// Throws core::InputError when the rates differ or are not positive, or when a delivered
/// signal is shorter than the mixture's timeline; core::Error when a component is silent.
DeliveredSnr MeasureDeliveredSnr(const Mix& mix, const Audio& delivered_mixture,
                                 const Audio& delivered_speech);

}  // namespace plavis::stimuli
