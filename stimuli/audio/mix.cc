#include "stimuli/audio/mix.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/text.h"

namespace plavis::stimuli {
namespace {

// Largest |SNR| accepted: beyond ±60 dB one component is below 16-bit quantisation of the
// other, so the SNR could not be exact in the file.
constexpr double kMaxAbsSnrDb = 60;

std::string Db(double value) { return core::Format("%+.2f", value); }

}  // namespace

void MixOptions::Check() const {
  if (!(std::abs(snr_db) <= kMaxAbsSnrDb)) {
    throw core::InputError("mix: snr_db " + core::FormatNumber(snr_db) +
                           " dB is outside [-60, +60] dB");
  }
  if (!(level_dbfs < 0 && level_dbfs >= -120)) {
    throw core::InputError("mix: level_dbfs " + core::FormatNumber(level_dbfs) +
                           ", expected a level in [-120, 0) dBFS");
  }
  if (!(lead_in_s >= 0 && lead_in_s <= 60) || !(lead_out_s >= 0 && lead_out_s <= 60)) {
    throw core::InputError("mix: lead_in_s " + core::FormatNumber(lead_in_s) + ", lead_out_s " +
                           core::FormatNumber(lead_out_s) + ", expected durations in [0, 60] s");
  }
  if (!(ramp_s >= 0) || ramp_s > lead_in_s || ramp_s > lead_out_s) {
    throw core::InputError("mix: ramp_s " + core::FormatNumber(ramp_s) +
                           " s, expected >= 0 and no longer than the lead-in (" +
                           core::FormatNumber(lead_in_s) + " s) and the lead-out (" +
                           core::FormatNumber(lead_out_s) +
                           " s), so that the fade does not touch the speech");
  }
}

void ApplyRamps(std::vector<float>& samples, std::int64_t ramp_samples) {
  const auto n = static_cast<std::int64_t>(samples.size());
  if (ramp_samples < 0 || 2 * ramp_samples > n) {
    throw core::InputError("ramps of " + std::to_string(ramp_samples) + " samples do not fit in " +
                           std::to_string(n) + " samples");
  }
  for (std::int64_t i = 0; i < ramp_samples; ++i) {
    const double w = 0.5 * (1 - std::cos(M_PI * (double(i) + 0.5) / double(ramp_samples)));
    samples[i] = static_cast<float>(samples[i] * w);
    samples[n - 1 - i] = static_cast<float>(samples[n - 1 - i] * w);
  }
}

std::vector<float> ShiftSamples(const std::vector<float>& samples, std::int64_t offset_samples) {
  const auto n = static_cast<std::int64_t>(samples.size());
  std::vector<float> out(n, 0.0f);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t source = i - offset_samples;
    if (source >= 0 && source < n) out[i] = samples[source];
  }
  return out;
}

namespace {

/// P_speech over the active samples (docs/STIMULI-AUDIO.md, "Mixing at an exact SNR"), and how
/// many they are; each segment checked against the speech's length.
struct ActivePower {
  double power = 0;
  std::int64_t samples = 0;
};

ActivePower ActiveSpeechPower(const Audio& speech, const std::vector<Segment>& active) {
  const auto speech_n = static_cast<std::int64_t>(speech.samples.size());
  double speech_energy = 0;
  std::int64_t active_n = 0;
  for (const Segment& segment : active) {
    if (segment.begin < 0 || segment.end > speech_n || segment.end <= segment.begin) {
      throw core::InputError("mix: active segment [" + std::to_string(segment.begin) + ", " +
                             std::to_string(segment.end) + ") is empty or outside the speech's " +
                             std::to_string(speech_n) + " samples");
    }
    speech_energy += MeanPower(speech.samples, segment.begin, segment.end) * segment.size();
    active_n += segment.size();
  }
  return {speech_energy / double(active_n), active_n};
}

struct Gains {
  double speech = 0, noise = 0;
};

/// Gains: (g_s² P_s) / (g_n² P_n) = 10^(SNR/10); the policy fixes the remaining degree.
Gains MixGains(const Audio& speech, const std::vector<float>& noise, std::int64_t lead_in,
               std::int64_t total, double p_speech, double p_noise, const MixOptions& options) {
  const auto speech_n = static_cast<std::int64_t>(speech.samples.size());
  const double level = std::pow(10.0, options.level_dbfs / 20);
  const double ratio = std::pow(10.0, options.snr_db / 20);  // RMS speech / RMS noise
  Gains g;
  switch (options.policy) {
    case LevelPolicy::kSpeechConstant:
      g.speech = level / std::sqrt(p_speech);
      g.noise = level / ratio / std::sqrt(p_noise);
      break;
    case LevelPolicy::kNoiseConstant:
      g.noise = level / std::sqrt(p_noise);
      g.speech = level * ratio / std::sqrt(p_speech);
      break;
    case LevelPolicy::kMixtureConstant: {
      // mean((g_s s + g_n n)²) over the mixture = g_s² (E_ss + 2 k E_sn + k² P_n), k = g_n/g_s.
      const double k = std::sqrt(p_speech) / (ratio * std::sqrt(p_noise));
      double e_ss = 0, e_sn = 0;
      for (std::int64_t i = 0; i < speech_n; ++i) {
        e_ss += double(speech.samples[i]) * speech.samples[i];
        e_sn += double(speech.samples[i]) * noise[lead_in + i];
      }
      e_ss /= double(total);
      e_sn /= double(total);
      const double mixture_power_per_gain2 = e_ss + 2 * k * e_sn + k * k * p_noise;
      g.speech = level / std::sqrt(mixture_power_per_gain2);
      g.noise = k * g.speech;
      break;
    }
  }
  return g;
}

/// The mixture's two float components: the scaled noise over the whole mixture, the scaled
/// speech after the lead-in.
void ScaleComponents(const Audio& speech, const std::vector<float>& noise, std::int64_t total,
                     Mix& mix) {
  const auto speech_n = static_cast<std::int64_t>(speech.samples.size());
  for (Audio* audio : {&mix.mixture, &mix.speech_part, &mix.noise_part}) {
    audio->sample_rate = speech.sample_rate;
    audio->samples.assign(total, 0.0f);
  }
  for (std::int64_t i = 0; i < total; ++i) {
    mix.noise_part.samples[i] = static_cast<float>(mix.noise_gain * noise[i]);
  }
  for (std::int64_t i = 0; i < speech_n; ++i) {
    mix.speech_part.samples[mix.speech_offset + i] =
        static_cast<float>(mix.speech_gain * speech.samples[i]);
  }
}

/// mix.mixture: the sum of the components, quantised; its peak into mix.peak_dbfs. Throws, with
/// a level that fits, when a sample would clip.
void QuantiseMixture(const MixOptions& options, Mix& mix) {
  const auto total = static_cast<std::int64_t>(mix.mixture.samples.size());
  double peak = 0;
  std::int64_t clip_at = -1;
  for (std::int64_t i = 0; i < total; ++i) {
    const float sum = mix.speech_part.samples[i] + mix.noise_part.samples[i];
    if (clip_at < 0 && WouldClip(sum, options.quantisation)) clip_at = i;
    mix.mixture.samples[i] = QuantiseSample(sum, options.quantisation);
    peak = std::max(peak, double(std::abs(mix.mixture.samples[i])));
  }
  mix.peak_dbfs = ToDbfs(peak);
  if (clip_at >= 0) {
    // A level that leaves 1 dB of headroom for this very noise (the gains scale linearly).
    const double fitting = options.level_dbfs - mix.peak_dbfs - 1;
    throw core::InputError("mix: at SNR " + Db(options.snr_db) + " dB and level " +
                           Db(options.level_dbfs) + " dBFS (" +
                           std::string(LevelPolicyName(options.policy)) +
                           "-constant) the mixture would clip: peak " + Db(mix.peak_dbfs) +
                           " dBFS, first clipped sample " + std::to_string(clip_at) +
                           "; use a lower level_dbfs, e.g. " + core::Format("%.1f", fitting) +
                           " dBFS (or another noise seed)");
  }
}

/// The power of (mixture − noise part) over the active samples (mix.active): the speech as the
/// quantised file carries it.
double QuantisedSpeechPower(const Mix& mix) {
  double residual = 0;
  for (const Segment& segment : mix.active) {
    for (std::int64_t i = segment.begin; i < segment.end; ++i) {
      const double d = double(mix.mixture.samples[i]) - mix.noise_part.samples[i];
      residual += d * d;
    }
  }
  return residual;
}

}  // namespace

Mix MixAtSnr(const Audio& speech, const std::vector<Segment>& active,
             const std::vector<float>& noise, const MixOptions& options) {
  options.Check();
  if (speech.sample_rate <= 0) {
    throw core::InputError("mix: speech sample rate " + std::to_string(speech.sample_rate) +
                           " Hz, expected a positive rate");
  }
  const int rate = speech.sample_rate;
  const auto speech_n = static_cast<std::int64_t>(speech.samples.size());
  const std::int64_t lead_in = std::llround(options.lead_in_s * rate);
  const std::int64_t lead_out = std::llround(options.lead_out_s * rate);
  const std::int64_t total = lead_in + speech_n + lead_out;
  if (static_cast<std::int64_t>(noise.size()) < total) {
    throw core::InputError("mix: the noise has " + std::to_string(noise.size()) +
                           " samples, the mixture needs " + std::to_string(total) + " (lead-in " +
                           std::to_string(lead_in) + " + speech " + std::to_string(speech_n) +
                           " + lead-out " + std::to_string(lead_out) + ")");
  }
  if (active.empty()) throw core::InputError("mix: no active speech segment");

  const ActivePower speech_power = ActiveSpeechPower(speech, active);
  const double p_noise = MeanPower(noise, 0, total);  // the whole noise segment used
  if (!(speech_power.power > 0)) throw core::InputError("mix: the active speech is silent");
  if (!(p_noise > 0)) throw core::InputError("mix: the noise is silent");
  const Gains gains = MixGains(speech, noise, lead_in, total, speech_power.power, p_noise, options);

  Mix mix;
  mix.speech_gain = gains.speech;
  mix.noise_gain = gains.noise;
  mix.speech_offset = lead_in;
  for (const Segment& segment : active)
    mix.active.push_back({lead_in + segment.begin, lead_in + segment.end});
  ScaleComponents(speech, noise, total, mix);
  // The achieved SNR from the scaled float components, over the same samples as the target.
  double scaled_speech = 0;
  for (const Segment& segment : mix.active) {
    scaled_speech +=
        MeanPower(mix.speech_part.samples, segment.begin, segment.end) * segment.size();
  }
  const double active_n = double(speech_power.samples);
  const double scaled_noise = MeanPower(mix.noise_part.samples, 0, total);
  mix.achieved_snr_db = 10 * std::log10(scaled_speech / active_n / scaled_noise);

  const std::int64_t ramp = std::llround(options.ramp_s * rate);
  ApplyRamps(mix.noise_part.samples, ramp);  // the speech lies inside the lead-in/-out: no fade
  QuantiseMixture(options, mix);
  mix.quantised_snr_db = 10 * std::log10(QuantisedSpeechPower(mix) / active_n / scaled_noise);
  return mix;
}

}  // namespace plavis::stimuli
