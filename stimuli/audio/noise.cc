#include "stimuli/audio/noise.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/random.h"

namespace plavis::stimuli {

std::vector<float> WhiteNoise(std::int64_t n, std::uint64_t seed) {
  if (n < 0) throw core::InputError("white noise: length " + std::to_string(n) + " < 0");
  core::Rng rng(seed);
  std::vector<float> out(n);
  for (float& x : out) x = static_cast<float>(core::Gaussian(rng));
  return out;
}

void SpeechShapedNoiseOptions::Check() const {
  if (lpc_order < 1 || lpc_order > 100) {
    throw core::InputError("speech-shaped noise: lpc_order " + std::to_string(lpc_order) +
                           ", expected 1 to 100");
  }
  if (warmup_samples < 0) {
    throw core::InputError("speech-shaped noise: warmup_samples " + std::to_string(warmup_samples) +
                           ", expected >= 0");
  }
}

std::vector<double> LevinsonDurbin(const std::vector<double>& r) {
  if (r.empty() || !(r[0] > 0)) {
    throw core::InputError("linear prediction: the signal has no power (r0 <= 0)");
  }
  const int order = static_cast<int>(r.size()) - 1;
  std::vector<double> a(order + 1, 0.0), previous(order + 1, 0.0);
  a[0] = 1;
  double error = r[0];
  for (int i = 1; i <= order; ++i) {
    double acc = r[i];
    for (int k = 1; k < i; ++k) acc += a[k] * r[i - k];
    const double reflection = -acc / error;
    previous = a;
    for (int k = 1; k < i; ++k) a[k] = previous[k] + reflection * previous[i - k];
    a[i] = reflection;
    error *= 1 - reflection * reflection;
    if (!(error > 0)) break;  // perfectly predictable: the remaining coefficients stay 0
  }
  return std::vector<double>(a.begin() + 1, a.end());
}

std::vector<float> SpeechShapedNoise(const Audio& speech, std::int64_t n, std::uint64_t seed,
                                     const SpeechShapedNoiseOptions& options) {
  options.Check();
  const int p = options.lpc_order;
  const std::vector<float>& x = speech.samples;
  if (static_cast<int>(x.size()) <= p) {
    throw core::InputError("speech-shaped noise: the speech has " + std::to_string(x.size()) +
                           " samples, fewer than the LPC order + 1 = " + std::to_string(p + 1));
  }
  // Biased autocorrelation (autocorrelation method): positive definite, so 1/A(z) is stable.
  std::vector<double> r(p + 1, 0.0);
  for (int lag = 0; lag <= p; ++lag) {
    double sum = 0;
    for (std::size_t i = lag; i < x.size(); ++i) sum += double(x[i]) * x[i - lag];
    r[lag] = sum / double(x.size());
  }
  if (!(r[0] > 0)) throw core::InputError("speech-shaped noise: the speech is silent");
  r[0] *= 1 + 1e-9;  // white-noise correction: keeps the recursion well conditioned
  const std::vector<double> a = LevinsonDurbin(r);

  const std::vector<float> white = WhiteNoise(n + options.warmup_samples, seed);
  std::vector<double> history(p, 0.0);  // y[t-1], ..., y[t-p] as a ring buffer
  std::size_t head = 0;
  std::vector<double> y(n);
  double power = 0;
  for (std::int64_t t = 0; t < n + options.warmup_samples; ++t) {
    double value = white[t];
    for (int k = 0; k < p; ++k) value -= a[k] * history[(head + k) % p];
    head = (head + p - 1) % p;
    history[head] = value;
    const std::int64_t out = t - options.warmup_samples;
    if (out >= 0) {
      y[out] = value;
      power += value * value;
    }
  }
  std::vector<float> result(n);
  const double scale = n > 0 ? 1 / std::sqrt(power / double(n)) : 1;
  for (std::int64_t i = 0; i < n; ++i) result[i] = static_cast<float>(y[i] * scale);
  return result;
}

}  // namespace plavis::stimuli
