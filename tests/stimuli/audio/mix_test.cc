#include "stimuli/audio/mix.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "stimuli/audio/noise.h"

namespace plavis::stimuli {
namespace {

// The stimulus build's bound on the achieved SNR (docs/STIMULI.md, "Audio in noise").
constexpr double kSnrToleranceDb = 0.05;
// The signals are floats (relative precision 6e-8); what is measured back from them against the
// closed forms in double: gains of order 0.3 and gain ratios of order 1 to 1e-6, the gain at
// -30 dBFS (0.09) to 1e-7, the achieved SNR to 1e-5 dB, levels and SNRs measured from the
// samples to 1e-4 dB (the precision docs/STIMULI-AUDIO.md states for the mixture-constant
// policy), a power of order 1e-4 to 1e-9, a faded noise sample and the ramp's weights to float
// rounding.
constexpr double kGainTolerance = 1e-6;
constexpr double kQuietGainTolerance = 1e-7;
constexpr double kAchievedSnrToleranceDb = 1e-5;
constexpr double kLevelToleranceDb = 1e-4;
constexpr double kPowerTolerance = 1e-9;
constexpr double kFloatSampleTolerance = 1e-9;
constexpr double kRampWeightTolerance = 1e-7;
// The same residual summed twice (here and in the mixer): rounding of the sums only.
constexpr double kSameSumToleranceDb = 1e-6;
// The peak of the same samples, equal but for the conversion to dB: a loose bound.
constexpr double kPeakToleranceDb = 1e-3;

// A sine of amplitude A over whole periods: mean power A²/2 exactly (up to float rounding).
Audio Sine(double amplitude, int rate, int period, int periods) {
  Audio audio{rate, std::vector<float>(period * periods)};
  for (std::size_t i = 0; i < audio.samples.size(); ++i) {
    audio.samples[i] = float(amplitude * std::sin(2 * M_PI * double(i) / period));
  }
  return audio;
}

// Sum of squares by hand, independent of MeanPower.
double Power(const std::vector<float>& x, std::size_t begin, std::size_t end) {
  double sum = 0;
  for (std::size_t i = begin; i < end; ++i) sum += double(x[i]) * double(x[i]);
  return sum / double(end - begin);
}

TEST(MixAtSnr, GainsInClosedFormForASineInASquareWave) {
  // Speech: sine A = 0.5 (P = 0.125), 100 samples a period. Noise: a square wave ±0.25
  // (P = 0.0625). Speech-constant at -38 dBFS: g_s = 10^(-38/20) / sqrt(0.125) and
  // g_n = 10^(-38/20) / 10^(SNR/20) / 0.25.
  const Audio speech = Sine(0.5, 44100, 100, 441);
  std::vector<float> noise(speech.samples.size());
  for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = (i / 7) % 2 ? 0.25f : -0.25f;
  const std::vector<Segment> all{{0, std::int64_t(speech.samples.size())}};
  for (double snr : {-24.0, 0.0, 6.0}) {
    MixOptions options;
    options.snr_db = snr;
    const Mix mix = MixAtSnr(speech, all, noise, options);
    const double level = std::pow(10.0, -38.0 / 20);
    EXPECT_NEAR(mix.speech_gain / (level / std::sqrt(0.125)), 1.0, kGainTolerance) << snr;
    EXPECT_NEAR(mix.noise_gain / (level / std::pow(10.0, snr / 20) / 0.25), 1.0, kGainTolerance)
        << snr;
    EXPECT_NEAR(mix.achieved_snr_db, snr, kAchievedSnrToleranceDb);
  }
}

TEST(MixAtSnr, ExactSnrInWhiteNoiseCheckedBySumOfSquares) {
  const Audio speech = Sine(0.3, 22050, 50, 441);  // 1 s; P = 0.045
  const std::int64_t n = speech.samples.size();
  MixOptions options;
  options.lead_in_s = 0.25;
  options.lead_out_s = 0.5;
  options.ramp_s = 0.01;
  const std::int64_t lead_in = 5513, lead_out = 11025;  // round(0.25 · 22050), 0.5 · 22050
  const std::int64_t total = lead_in + n + lead_out;
  const std::vector<float> noise = WhiteNoise(total + 1000, 42);  // longer than needed
  const std::vector<Segment> active{{0, n}};
  for (double snr : {-24.0, 0.0, 6.0}) {
    options.snr_db = snr;
    const Mix mix = MixAtSnr(speech, active, noise, options);
    ASSERT_EQ(std::int64_t(mix.mixture.samples.size()), total);
    EXPECT_EQ(mix.speech_offset, lead_in);
    EXPECT_EQ(mix.mixture.sample_rate, 22050);
    // Speech power: the sine's A²/2 times the gain², i.e. the -38 dBFS level.
    const double p_speech = Power(mix.speech_part.samples, lead_in, lead_in + n);
    EXPECT_NEAR(10 * std::log10(p_speech), -38, kLevelToleranceDb);
    EXPECT_NEAR(p_speech, mix.speech_gain * mix.speech_gain * 0.045, kPowerTolerance);
    // Noise power over the whole segment used, by hand from the input noise and the gain.
    const double p_noise = mix.noise_gain * mix.noise_gain * Power(noise, 0, total);
    const double snr_by_hand = 10 * std::log10(p_speech / p_noise);
    EXPECT_NEAR(snr_by_hand, snr, kSnrToleranceDb);
    EXPECT_NEAR(mix.achieved_snr_db, snr_by_hand, kLevelToleranceDb);
    // In the 16-bit file: speech = mixture - noise over the active part.
    double residual = 0;
    for (std::int64_t i = lead_in; i < lead_in + n; ++i) {
      const double d = double(mix.mixture.samples[i]) - mix.noise_part.samples[i];
      residual += d * d;
    }
    EXPECT_NEAR(10 * std::log10(residual / n / p_noise), snr, kSnrToleranceDb);
    EXPECT_NEAR(mix.quantised_snr_db, 10 * std::log10(residual / n / p_noise), kSameSumToleranceDb);
    // Every sample a multiple of 2^-15.
    for (std::int64_t i = 0; i < total; i += 997) {
      const double steps = mix.mixture.samples[i] * 32768.0;
      EXPECT_EQ(steps, std::round(steps));
    }
    // The fade: first sample of the ramp weighted by ½(1 − cos(π·½/221)), R = round(220.5).
    const double w0 = 0.5 * (1 - std::cos(M_PI * 0.5 / 221));
    EXPECT_NEAR(mix.noise_part.samples[0], mix.noise_gain * noise[0] * w0, kFloatSampleTolerance);
    EXPECT_EQ(mix.speech_part.samples[lead_in - 1], 0.0f);
    EXPECT_EQ(mix.speech_part.samples[lead_in + n], 0.0f);
    // Peak in dBFS from the samples.
    float peak = 0;
    for (float x : mix.mixture.samples) peak = std::max(peak, std::abs(x));
    EXPECT_NEAR(mix.peak_dbfs, 20 * std::log10(peak), kPeakToleranceDb);
  }
}

TEST(MixAtSnr, NoisePowerOverTheWholeSegmentUsed) {
  // Lead-in of 1000 samples of a ±0.4 square wave (P = 0.16), then ±0.2 under the speech
  // (P = 0.04), then unused samples of ±0.9: P_noise = (0.16 + 0.04) / 2 = 0.1, so at 0 dB and
  // -20 dBFS: g_n = 0.1 / sqrt(0.1), and not 0.1 / sqrt(0.04) (noise under the speech only).
  const Audio speech = Sine(0.5, 1000, 100, 10);  // 1000 samples, P = 0.125
  std::vector<float> noise(3000);
  for (std::size_t i = 0; i < noise.size(); ++i) {
    const float amplitude = i < 1000 ? 0.4f : i < 2000 ? 0.2f : 0.9f;
    noise[i] = i % 2 ? amplitude : -amplitude;
  }
  MixOptions options;
  options.level_dbfs = -20;
  options.lead_in_s = 1.0;
  const Mix mix = MixAtSnr(speech, {{0, 1000}}, noise, options);
  EXPECT_NEAR(mix.speech_gain, 0.1 / std::sqrt(0.125), kGainTolerance);
  EXPECT_NEAR(mix.noise_gain, 0.1 / std::sqrt(0.1), kGainTolerance);
  EXPECT_EQ(mix.mixture.samples.size(), 2000u);
}

TEST(MixAtSnr, PowerOnlyOverTheActivePart) {
  // Speech: 0.5 s silence then the sine; the active segment is the sine only, so the gain is
  // that of the sine alone: 10^(-30/20) / sqrt(0.5²/2).
  Audio speech = Sine(0.5, 8000, 80, 100);
  speech.samples.insert(speech.samples.begin(), 4000, 0.0f);
  const std::vector<float> noise = WhiteNoise(speech.samples.size(), 1);
  MixOptions options;
  options.snr_db = 0;
  options.level_dbfs = -30;
  const Mix mix = MixAtSnr(speech, {{4000, 12000}}, noise, options);
  EXPECT_NEAR(mix.speech_gain, std::pow(10.0, -30.0 / 20) / std::sqrt(0.125), kQuietGainTolerance);
}

TEST(MixAtSnr, NoiseAndMixtureConstantPolicies) {
  const Audio speech = Sine(0.2, 16000, 40, 400);
  const std::vector<float> noise = WhiteNoise(speech.samples.size() + 8000, 3);
  const std::vector<Segment> all{{0, std::int64_t(speech.samples.size())}};
  MixOptions options;
  options.level_dbfs = -30;
  options.lead_in_s = 0.25;
  options.lead_out_s = 0.25;
  options.quantisation = SampleFormat::kFloat32;
  for (double snr : {-18.0, 6.0}) {
    options.snr_db = snr;
    options.policy = LevelPolicy::kNoiseConstant;
    const Mix by_noise = MixAtSnr(speech, all, noise, options);
    const auto& nz = by_noise.noise_part.samples;
    EXPECT_NEAR(10 * std::log10(Power(nz, 0, nz.size())), -30, kLevelToleranceDb);
    EXPECT_NEAR(by_noise.achieved_snr_db, snr, kSnrToleranceDb);
    options.policy = LevelPolicy::kMixtureConstant;
    const Mix by_mixture = MixAtSnr(speech, all, noise, options);
    const auto& m = by_mixture.mixture.samples;
    EXPECT_NEAR(10 * std::log10(Power(m, 0, m.size())), -30, kLevelToleranceDb);
    EXPECT_NEAR(by_mixture.achieved_snr_db, snr, kSnrToleranceDb);
  }
}

std::string MixError(const Audio& speech, const std::vector<float>& noise,
                     const MixOptions& options) {
  try {
    MixAtSnr(speech, {{0, std::int64_t(speech.samples.size())}}, noise, options);
  } catch (const core::InputError& error) {
    return error.what();
  }
  return "";
}

TEST(MixAtSnr, InputErrors) {
  const Audio speech = Sine(0.5, 8000, 80, 100);
  const std::vector<float> noise = WhiteNoise(8000, 1);
  MixOptions options;
  options.lead_in_s = 0.5;
  EXPECT_EQ(MixError(speech, noise, options),
            "mix: the noise has 8000 samples, the mixture needs 12000 (lead-in 4000 + speech "
            "8000 + lead-out 0)");
  options = {};
  options.snr_db = 61;
  EXPECT_EQ(MixError(speech, noise, options), "mix: snr_db 61 dB is outside [-60, +60] dB");
  options = {};
  options.ramp_s = 0.1;
  EXPECT_NE(MixError(speech, noise, options).find("mix: ramp_s 0.1 s"), std::string::npos);
  // White noise at -24 dB SNR with the speech at -10 dBFS: noise RMS +14 dBFS, clips.
  options = {};
  options.snr_db = -24;
  options.level_dbfs = -10;
  const std::string clip = MixError(speech, noise, options);
  EXPECT_EQ(clip.substr(0, 90),
            "mix: at SNR -24.00 dB and level -10.00 dBFS (speech-constant) the mixture would "
            "clip: peak");
  EXPECT_NE(clip.find("use a lower level_dbfs"), std::string::npos);
  EXPECT_THROW(MixAtSnr(speech, {{0, 9000}}, noise, MixOptions{}), core::InputError);
  EXPECT_THROW(MixAtSnr(speech, {}, noise, MixOptions{}), core::InputError);
}

TEST(Ramps, RaisedCosine) {
  std::vector<float> x(6, 1.0f);
  ApplyRamps(x, 2);
  // w(0) = ½(1 − cos(π/4)), w(1) = ½(1 − cos(3π/4)).
  EXPECT_NEAR(x[0], 0.5 * (1 - std::sqrt(0.5)), kRampWeightTolerance);
  EXPECT_NEAR(x[1], 0.5 * (1 + std::sqrt(0.5)), kRampWeightTolerance);
  EXPECT_EQ(x[2], 1.0f);
  EXPECT_EQ(x[3], 1.0f);
  EXPECT_NEAR(x[4], x[1], kRampWeightTolerance);
  EXPECT_NEAR(x[5], x[0], kRampWeightTolerance);
  EXPECT_THROW(ApplyRamps(x, 4), core::InputError);
}

TEST(Shift, DelaysAndAdvancesByWholeSamples) {
  const std::vector<float> x{1, 2, 3, 4};
  EXPECT_EQ(ShiftSamples(x, 1), (std::vector<float>{0, 1, 2, 3}));
  EXPECT_EQ(ShiftSamples(x, -2), (std::vector<float>{3, 4, 0, 0}));
  EXPECT_EQ(ShiftSamples(x, 0), x);
  EXPECT_EQ(ShiftSamples(x, 9), (std::vector<float>{0, 0, 0, 0}));
}

}  // namespace
}  // namespace plavis::stimuli
