// Tests of MeasureDeliveredSnr against delivered signals made by hand: components scaled by
// known gains (the changes are 20 log10 of the gains) and a rate doubled by repeating every
// sample (the powers are those of the mixture).
#include "stimuli/audio/delivered_snr.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "stimuli/audio/noise.h"

namespace plavis::stimuli {
namespace {

// The delivered components are the mix's samples scaled in double and rounded to float again:
// their powers to about 1e-6 relative, 1e-5 dB.
constexpr double kFloatRoundingDb = 1e-5;
// The same against the requested SNR, with a looser bound (the mix's achieved SNR is within
// 2e-8 dB of the request: docs/STIMULI.md, "Audio in noise").
constexpr double kNominalSnrToleranceDb = 1e-4;
// The same samples at twice the rate: the same powers up to the rounding of the sums.
constexpr double kSameSamplesDb = 1e-6;

// A 0.5 s sine burst in white noise at 0 dB SNR, 0.1 s of noise alone either side, 50 ms fades.
Mix TestMix(double snr_db) {
  constexpr int kRate = 8000;
  Audio speech{kRate, std::vector<float>(4000)};
  for (std::size_t i = 0; i < speech.samples.size(); ++i)
    speech.samples[i] = static_cast<float>(0.5 * std::sin(2 * M_PI * 300.0 * double(i) / kRate));
  MixOptions options;
  options.snr_db = snr_db;
  options.lead_in_s = options.lead_out_s = 0.1;
  options.ramp_s = 0.05;
  return MixAtSnr(speech, {{0, 4000}}, WhiteNoise(5600, 7), options);
}

// delivered speech = a · speech_part, delivered mixture = delivered speech + b · (the file's
// noise), at the mixture's rate.
struct Delivered {
  Audio mixture, speech;
};
Delivered Scaled(const Mix& mix, double a, double b) {
  Delivered d{{mix.mixture.sample_rate, {}}, {mix.mixture.sample_rate, {}}};
  for (std::size_t i = 0; i < mix.mixture.samples.size(); ++i) {
    const double speech = mix.speech_part.samples[i];
    const double noise = double(mix.mixture.samples[i]) - speech;
    d.speech.samples.push_back(static_cast<float>(a * speech));
    d.mixture.samples.push_back(static_cast<float>(a * speech + b * noise));
  }
  return d;
}

TEST(MeasureDeliveredSnr, ScaledComponentsChangeTheSnrByTheirGains) {
  for (double snr : {-24.0, 0.0, 6.0}) {
    const Mix mix = TestMix(snr);
    // Speech −0.05 dB, noise −0.30 dB: the SNR rises by 0.25 dB.
    const Delivered d = Scaled(mix, std::pow(10.0, -0.05 / 20), std::pow(10.0, -0.30 / 20));
    const DeliveredSnr r = MeasureDeliveredSnr(mix, d.mixture, d.speech);
    EXPECT_NEAR(r.speech_change_db, -0.05, kFloatRoundingDb) << snr;
    EXPECT_NEAR(r.noise_change_db, -0.30, kFloatRoundingDb) << snr;
    EXPECT_NEAR(r.snr_db, mix.achieved_snr_db + 0.25, kFloatRoundingDb) << snr;
    EXPECT_NEAR(r.snr_db, snr + 0.25, kNominalSnrToleranceDb) << snr;
  }
}

TEST(MeasureDeliveredSnr, TimesAreMappedBetweenRatesAndThePaddingIsIgnored) {
  const Mix mix = TestMix(-6);
  const Delivered same = Scaled(mix, 1, 1);
  // Twice the rate, every sample twice: the same powers over the same stretches of time; then
  // 1000 samples of loud padding after the timeline's end, which must not count.
  Delivered doubled{{16000, {}}, {16000, {}}};
  for (std::size_t i = 0; i < same.mixture.samples.size(); ++i) {
    for (int k = 0; k < 2; ++k) {
      doubled.mixture.samples.push_back(same.mixture.samples[i]);
      doubled.speech.samples.push_back(same.speech.samples[i]);
    }
  }
  doubled.mixture.samples.resize(doubled.mixture.samples.size() + 1000, 0.9f);
  doubled.speech.samples.resize(doubled.speech.samples.size() + 1000, -0.9f);
  const DeliveredSnr r = MeasureDeliveredSnr(mix, doubled.mixture, doubled.speech);
  EXPECT_NEAR(r.speech_change_db, 0.0, kSameSamplesDb);
  EXPECT_NEAR(r.noise_change_db, 0.0, kSameSamplesDb);
  EXPECT_NEAR(r.snr_db, mix.achieved_snr_db, kSameSamplesDb);
}

TEST(MeasureDeliveredSnr, ShortOrMismatchedSignalsAreRefused) {
  const Mix mix = TestMix(0);
  Delivered d = Scaled(mix, 1, 1);
  d.mixture.samples.resize(d.mixture.samples.size() - 1);
  try {
    MeasureDeliveredSnr(mix, d.mixture, d.speech);
    ADD_FAILURE() << "a short delivered mixture was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("need 5600"), std::string::npos) << e.what();
  }
  d = Scaled(mix, 1, 1);
  d.speech.sample_rate = 16000;
  EXPECT_THROW(MeasureDeliveredSnr(mix, d.mixture, d.speech), core::InputError);
  d = Scaled(mix, 0, 1);  // the speech lost on the way
  EXPECT_THROW(MeasureDeliveredSnr(mix, d.mixture, d.speech), core::Error);
}

}  // namespace
}  // namespace plavis::stimuli
