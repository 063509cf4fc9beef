#pragma once
// Speech in noise at an exact signal-to-noise ratio (thesis section 5.4.1.1, experiment I: white
// noise at SNR in {-24, -18, -12, -6, 0, +6} dB; docs/STIMULI-AUDIO.md for the definition of the
// SNR).

#include <cstdint>
#include <vector>

#include "stimuli/audio/activity.h"
#include "stimuli/audio/audio.h"
#include "stimuli/audio/level_policy.h"

namespace plavis::stimuli {

/// Options of MixAtSnr.
struct MixOptions {
  double snr_db = 0;  ///< target SNR, dB, in [-60, +60]
  LevelPolicy policy = LevelPolicy::kSpeechConstant;
  /// RMS in dBFS (RMS 1.0 = 0 dBFS) of what `policy` holds constant. −38 dBFS for the active
  /// speech puts white noise at −24 dB SNR (the experiment's lowest) at −14 dBFS RMS: full
  /// scale is then 5.01 standard deviations of the Gaussian noise, exceeded by one sample in
  /// 1.86 million (erfc(5.01/√2)): some sample of a 0.83-s [aba] at 22 050 Hz passes it for
  /// 0.98 % of the noise seeds (measured: 17 of seeds 1-2000; none at −18 dB, 10 σ). A mixture
  /// that would clip is refused with an error, never clipped or rescaled: take another seed
  /// or a lower level for the whole set (docs/notes-audio.md).
  double level_dbfs = -38;
  double lead_in_s = 0;   ///< noise alone before the speech, s
  double lead_out_s = 0;  ///< noise alone after the speech, s
  /// Raised-cosine fade-in and fade-out of the mixture, s; must fit inside the lead-in and the
  /// lead-out, so the fade never touches the speech. The SNR is defined before the fade.
  double ramp_s = 0.0;
  SampleFormat quantisation = SampleFormat::kPcm16;  ///< the format the mixture is written in

  void Check() const;  ///< throws core::InputError naming the bad field
};

/// The result of MixAtSnr. `mixture` is quantised to MixOptions::quantisation (WriteWav of it
/// stores exactly these values); `speech_part` and `noise_part` are the scaled (and faded)
/// components in float, aligned with the mixture, so that mixture ≈ speech_part + noise_part.
struct Mix {
  Audio mixture;
  Audio speech_part;
  Audio noise_part;
  double speech_gain = 0;  ///< factor applied to the input speech
  double noise_gain = 0;   ///< factor applied to the input noise
  /// 10 log10(P_speech / P_noise) of the scaled components before quantisation (and before the
  /// fade): P_speech over the active samples, P_noise over the whole noise segment used.
  double achieved_snr_db = 0;
  /// The same from the quantised mixture: P of (mixture − noise_part) over the active samples
  /// against P_noise of the unfaded scaled noise; differs from achieved_snr_db only by the
  /// quantisation error.
  double quantised_snr_db = 0;
  double peak_dbfs = 0;            ///< 20 log10 max |mixture|
  std::int64_t speech_offset = 0;  ///< first sample of the speech in the mixture (the lead-in)
  /// The active segments over which P_speech was measured, in the mixture's samples (the input
  /// segments shifted by speech_offset).
  std::vector<Segment> active;
};

/// Mixes `speech` with `noise` at exactly `options.snr_db` (docs/STIMULI-AUDIO.md): SNR = 10
/// log10(P_speech / P_noise), P_speech the mean power of the speech over the `active` segments
/// (samples of `speech`, ActiveFromLabels or DetectActive), P_noise the mean power of the noise
/// over the whole segment used: noise[0, lead_in + speech + lead_out). The speech starts after the
/// lead-in. Gains from the policy; then the fade, then quantisation.
/// Throws core::InputError: bad options; the noise shorter than needed (naming both
/// lengths); empty or out-of-range active segments, silent active speech or silent noise; a
/// mixture that would clip after quantisation (naming the SNR, the level, the peak and a level
/// that would fit) — the mixture is never rescaled silently.
Mix MixAtSnr(const Audio& speech, const std::vector<Segment>& active,
             const std::vector<float>& noise, const MixOptions& options);

/// Raised-cosine fades (Hann half-windows) over the first and last `ramp_samples` samples, in
/// place: w(i) = ½ (1 − cos(π (i + ½) / R)) for i = 0 … R−1 at the start, mirrored at the end,
/// so the fade is symmetric and never exactly 0 or 1 inside the ramp. Throws
/// core::InputError if 2·ramp_samples exceeds the signal's length.
void ApplyRamps(std::vector<float>& samples, std::int64_t ramp_samples);

/// The signal shifted by an exact number of samples, same length: offset_samples > 0 delays
/// (zeros in front, the end dropped), < 0 advances (the start dropped, zeros at the end). Used
/// to align dubbed audio with a video (the McGurk stimuli).
std::vector<float> ShiftSamples(const std::vector<float>& samples, std::int64_t offset_samples);

}  // namespace plavis::stimuli
