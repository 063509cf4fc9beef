#pragma once
// Mono audio in memory and WAV files (libsndfile), with the quantisation of the sample formats
// plavis writes, so that callers can predict exactly what a file will hold.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace plavis::stimuli {

/// Mono audio, full scale ±1 (a sample of 1.0 is the largest value a PCM file can hold).
struct Audio {
  int sample_rate = 0;         ///< Hz
  std::vector<float> samples;  ///< mono

  double duration_s() const { return sample_rate > 0 ? double(samples.size()) / sample_rate : 0; }
};

/// Sample formats of written WAV files.
enum class SampleFormat {
  kPcm16,   ///< 16-bit integer, steps of 2^-15 (the default: what players and browsers expect)
  kPcm24,   ///< 24-bit integer, steps of 2^-23
  kFloat32  ///< IEEE float, no quantisation
};

/// Reads any mono file libsndfile reads (WAV, AIFF, FLAC, ...) as floats in ±1 (integer
/// formats divided by 2^(bits-1)). Throws core::InputError naming the file if it cannot be
/// read, is empty, or has more than one channel (plavis does not mix down silently: mix to
/// mono first so that the choice of mix is yours).
Audio ReadWav(const std::filesystem::path& path);

/// Writes `audio` as a WAV file in `format`, atomically (encoded in memory, written to a
/// temporary name and renamed). Integer formats are rounded to the nearest step,
/// QuantiseSample() below, so ReadWav gives back exactly Quantise(audio.samples, format).
/// Throws core::InputError naming the file if a sample would clip (see WouldClip), if the
/// sample rate is not positive, or if the file cannot be written.
void WriteWav(const std::filesystem::path& path, const Audio& audio,
              SampleFormat format = SampleFormat::kPcm16);

/// The value a sample takes in a file of `format`: round(x·2^(b-1))/2^(b-1) for b-bit PCM, the
/// float itself for kFloat32.
float QuantiseSample(float x, SampleFormat format);

/// True if the sample cannot be stored unclipped: for b-bit PCM round(x·2^(b-1)) outside
/// [-2^(b-1), 2^(b-1) - 1]; for float |x| > 1 (it would clip at playback).
bool WouldClip(float x, SampleFormat format);

/// Quantises every sample (QuantiseSample).
std::vector<float> Quantise(const std::vector<float>& samples, SampleFormat format);

/// Mean power Σx²/N over samples [begin, end) (double accumulation); 0 for an empty range.
double MeanPower(const std::vector<float>& samples, std::int64_t begin, std::int64_t end);

/// Level in dB relative to full scale of an RMS or a peak value: 20 log10(value), where an
/// RMS of 1.0 (a full-scale square wave) is 0 dBFS; a full-scale sine is then −3.01 dBFS.
double ToDbfs(double value);

}  // namespace plavis::stimuli
