#include "stimuli/audio/delivered_snr.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// Sample index at `to_rate` of the time of sample `i` at `from_rate`, rounded to the nearest.
std::int64_t MapIndex(std::int64_t i, int from_rate, int to_rate) {
  return std::llround(static_cast<double>(i) * to_rate / from_rate);
}

// 10 log10(a / b), refusing a silent reference.
double ChangeDb(double delivered, double reference, const char* what) {
  if (!(reference > 0) || !(delivered > 0)) {
    throw core::Error(std::string("delivered SNR: the ") + what + " is silent");
  }
  return 10 * std::log10(delivered / reference);
}

}  // namespace

DeliveredSnr MeasureDeliveredSnr(const Mix& mix, const Audio& delivered_mixture,
                                 const Audio& delivered_speech) {
  const int rate = mix.mixture.sample_rate;
  const int out_rate = delivered_mixture.sample_rate;
  if (rate <= 0 || out_rate <= 0 || delivered_speech.sample_rate != out_rate) {
    throw core::InputError(
        "delivered SNR: expected positive rates and the same rate for the "
        "delivered mixture and speech, got " +
        std::to_string(out_rate) + " and " + std::to_string(delivered_speech.sample_rate) + " Hz");
  }
  const auto total = static_cast<std::int64_t>(mix.mixture.samples.size());
  const std::int64_t out_total = MapIndex(total, rate, out_rate);
  for (const Audio* a : {&delivered_mixture, &delivered_speech}) {
    if (static_cast<std::int64_t>(a->samples.size()) < out_total) {
      throw core::InputError("delivered SNR: a delivered signal has " +
                             std::to_string(a->samples.size()) + " samples, the mixture's " +
                             std::to_string(total) + " samples at " + std::to_string(rate) +
                             " Hz need " + std::to_string(out_total) + " at " +
                             std::to_string(out_rate) + " Hz");
    }
  }
  if (mix.active.empty()) throw core::InputError("delivered SNR: the mix has no active segment");

  // Speech: the same active stretches of time in both signals.
  double speech_in = 0, speech_out = 0;
  std::int64_t n_in = 0, n_out = 0;
  for (const Segment& s : mix.active) {
    speech_in += MeanPower(mix.speech_part.samples, s.begin, s.end) * double(s.size());
    n_in += s.size();
    const std::int64_t b = MapIndex(s.begin, rate, out_rate), e = MapIndex(s.end, rate, out_rate);
    speech_out += MeanPower(delivered_speech.samples, b, e) * double(e - b);
    n_out += e - b;
  }
  // Noise: the whole timeline, as written in the file and as delivered.
  double noise_in = 0, noise_out = 0;
  for (std::int64_t i = 0; i < total; ++i) {
    const double d = double(mix.mixture.samples[i]) - mix.speech_part.samples[i];
    noise_in += d * d;
  }
  for (std::int64_t i = 0; i < out_total; ++i) {
    const double d = double(delivered_mixture.samples[i]) - delivered_speech.samples[i];
    noise_out += d * d;
  }
  DeliveredSnr r;
  r.speech_change_db =
      ChangeDb(speech_out / double(n_out), speech_in / double(n_in), "active speech");
  r.noise_change_db = ChangeDb(noise_out / double(out_total), noise_in / double(total), "noise");
  r.snr_db = mix.achieved_snr_db + r.speech_change_db - r.noise_change_db;
  return r;
}

}  // namespace plavis::stimuli
