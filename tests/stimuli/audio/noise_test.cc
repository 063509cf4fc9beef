#include "stimuli/audio/noise.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// 200 000 Gaussian samples: standard errors of the mean 1 / √n = 0.0022 and of the variance
// √(2 / n) = 0.0032; five of them.
constexpr double kMeanTolerance = 0.011;
constexpr double kVarianceTolerance = 0.016;
// Levinson-Durbin on an exact AR(1) autocorrelation: the predictor up to double rounding.
constexpr double kDoubleRounding = 1e-12;
// A lag-1 correlation over 100 000 samples: standard error √((1 − ρ²) / n) = 0.0014 for ρ = 0.9
// (and as much again in the fit of the speech's ρ), 0.0032 for ρ = 0; about six of them.
constexpr double kAr1CorrelationTolerance = 0.01;
constexpr double kWhiteCorrelationTolerance = 0.02;
// Scaled to unit mean power over all its samples; the sum here leaves out the first (1e-5 of it).
constexpr double kUnitPowerTolerance = 1e-3;

TEST(WhiteNoise, ReproducibleUnitVariance) {
  const std::vector<float> a = WhiteNoise(200000, 7);
  EXPECT_EQ(a, WhiteNoise(200000, 7));
  EXPECT_NE(a, WhiteNoise(200000, 8));
  double sum = 0, sum2 = 0;
  for (float x : a) {
    sum += x;
    sum2 += double(x) * x;
  }
  const double n = a.size();
  // Standard errors: mean 1/sqrt(n) = 0.0022, variance sqrt(2/n) = 0.0032; 5 of them allowed.
  EXPECT_NEAR(sum / n, 0.0, kMeanTolerance);
  EXPECT_NEAR(sum2 / n, 1.0, kVarianceTolerance);
  EXPECT_TRUE(WhiteNoise(0, 1).empty());
}

TEST(Lpc, LevinsonDurbinOnAnAr1Autocorrelation) {
  // x[t] = 0.9 x[t-1] + e[t]: r_k = 0.9^k / (1 - 0.81), whose predictor is A(z) = 1 - 0.9 z^-1.
  std::vector<double> r(6);
  for (int k = 0; k < 6; ++k) r[k] = std::pow(0.9, k) / 0.19;
  const std::vector<double> a = LevinsonDurbin(r);
  ASSERT_EQ(a.size(), 5u);
  EXPECT_NEAR(a[0], -0.9, kDoubleRounding);
  for (int k = 1; k < 5; ++k) EXPECT_NEAR(a[k], 0.0, kDoubleRounding);
  EXPECT_THROW(LevinsonDurbin({0.0, 0.0}), core::InputError);
}

TEST(SpeechShapedNoise, FollowsTheSpectrumOfTheSpeech) {
  // "Speech" that is an AR(1) process with rho = 0.9: its normalised lag-1 autocorrelation is
  // 0.9, and a noise with the same spectrum envelope has the same.
  Audio speech{22050, std::vector<float>(100000)};
  const std::vector<float> e = WhiteNoise(speech.samples.size(), 99);
  double state = 0;
  for (std::size_t t = 0; t < e.size(); ++t) speech.samples[t] = float(state = 0.9 * state + e[t]);
  const std::vector<float> noise = SpeechShapedNoise(speech, 100000, 5);
  EXPECT_EQ(noise, SpeechShapedNoise(speech, 100000, 5));
  double r0 = 0, r1 = 0;
  for (std::size_t t = 1; t < noise.size(); ++t) {
    r0 += double(noise[t]) * noise[t];
    r1 += double(noise[t]) * noise[t - 1];
  }
  EXPECT_NEAR(r1 / r0, 0.9, kAr1CorrelationTolerance);
  EXPECT_NEAR(r0 / (noise.size() - 1), 1.0, kUnitPowerTolerance);  // scaled to unit mean power
  // White "speech" gives white noise: lag-1 correlation about 0 (standard error 0.003).
  Audio white{22050, WhiteNoise(100000, 3)};
  const std::vector<float> flat = SpeechShapedNoise(white, 100000, 5);
  double f0 = 0, f1 = 0;
  for (std::size_t t = 1; t < flat.size(); ++t) {
    f0 += double(flat[t]) * flat[t];
    f1 += double(flat[t]) * flat[t - 1];
  }
  EXPECT_NEAR(f1 / f0, 0.0, kWhiteCorrelationTolerance);
}

TEST(SpeechShapedNoise, RefusesSilence) {
  EXPECT_THROW(SpeechShapedNoise(Audio{22050, std::vector<float>(1000, 0.0f)}, 10, 1),
               core::InputError);
  EXPECT_THROW(SpeechShapedNoise(Audio{22050, std::vector<float>(5, 0.1f)}, 10, 1),
               core::InputError);
  SpeechShapedNoiseOptions bad;
  bad.lpc_order = 0;
  EXPECT_THROW(bad.Check(), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
