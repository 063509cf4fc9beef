#pragma once
// Seeded masking noise: the same seed gives the same samples, so that stimulus sets are
// reproducible (docs/STIMULI-AUDIO.md, "Noise").

#include <cstdint>
#include <vector>

#include "stimuli/audio/audio.h"
#include "stimuli/audio/noise_kind.h"

namespace plavis::stimuli {

/// `n` samples of Gaussian white noise, mean 0, variance 1 (core::Gaussian on core::Rng seeded
/// with `seed`): the same seed gives the same samples on every platform. The mixer scales it.
std::vector<float> WhiteNoise(std::int64_t n, std::uint64_t seed);

/// Options of SpeechShapedNoise.
struct SpeechShapedNoiseOptions {
  /// Order of the all-pole (LPC) model of the long-term spectrum: 20 poles resolve the
  /// formant-region envelope of a 22-kHz signal without following single harmonics.
  int lpc_order = 20;
  /// Samples run through the filter and dropped before the output, so that the output does not
  /// start with the filter's transient from rest.
  int warmup_samples = 4096;

  void Check() const;  ///< throws core::InputError naming the bad field
};

/// Speech-shaped noise: white noise (WhiteNoise(seed)) through the all-pole filter 1/A(z)
/// fitted to the long-term spectrum of `speech` by linear prediction (autocorrelation method
/// over the whole signal, Levinson-Durbin recursion), scaled to unit mean power over the `n`
/// output samples. Same spectrum envelope as the speech, no temporal structure. Throws
/// core::InputError if the speech is silent or shorter than the LPC order.
std::vector<float> SpeechShapedNoise(const Audio& speech, std::int64_t n, std::uint64_t seed,
                                     const SpeechShapedNoiseOptions& options = {});

/// The LPC coefficients a_1..a_p of A(z) = 1 + Σ a_k z^-k for the autocorrelation r_0..r_p
/// (Levinson-Durbin); exposed for tests. Throws core::InputError if r_0 <= 0.
std::vector<double> LevinsonDurbin(const std::vector<double>& autocorrelation);

}  // namespace plavis::stimuli
