// The build's audio phase (build_phases.h: MixAudioVariants): every audio variant of the set mixed
// at its SNR, with the speech part sent through each container's delivery path.

#include <cmath>
#include <utility>

#include "core/error.h"
#include "core/progress.h"
#include "stimuli/audio/noise.h"
#include "stimuli/set/build_phases.h"
#include "stimuli/set/job_pool.h"

namespace plavis::stimuli {
namespace {

using Clock = BuildClock;

/// A mix's clean speech (speech_part) through each container's audio path, as WriteStimulus
/// would put it under a video of `frames` at `fps` (every condition's video of a token lasts
/// that long): the reference that the delivered SNR subtracts from the decoded file.
std::map<Container, Audio> DeliveredSpeech(const Mix& mix, const std::vector<Container>& containers,
                                           double fps, int frames) {
  const AudioInput clean{mix.speech_part.samples.data(), mix.speech_part.samples.size(),
                         mix.speech_part.sample_rate, 0.0};
  const AudioOptions options;
  std::map<Container, Audio> out;
  for (Container k : containers) {
    const TrackTiming timing{k, Rational{static_cast<int>(std::lround(fps)), 1}, frames};
    out[k] = Audio{options.sample_rate, DeliveredAudio(timing, clean, options)};
  }
  return out;
}

AudioVariants PlanAudioVariants(const std::vector<PlannedStimulus>& plan) {
  AudioVariants variants;
  for (const auto& s : plan) {
    const std::string key = AudioKey(s);
    if (variants.index_of_key.count(key)) continue;
    variants.index_of_key[key] = static_cast<int>(variants.list.size());
    AudioVariant v;
    v.key = key;
    v.plan = &s;
    variants.list.push_back(std::move(v));
  }
  return variants;
}

/// The audio token's speech placed on the video token's timeline.
struct PlacedSpeech {
  Audio kept;                   ///< the speech, its silent head or tail cut where it overflows
  std::vector<Segment> active;  ///< in kept's samples
  long long start = 0;          ///< kept's first sample on the timeline
  double shift_ms = 0;          ///< McGurk: start relative to the video token's speech start
};

/// Congruent: at the lead-in. McGurk: so that the audio token's landmark falls on the video
/// token's landmark (sample accurate), then moved by the asynchrony. The recording's silent
/// head or tail may be cut where the shift pushes it out of the video's timeline; its labelled
/// (active) speech may not (InputError naming the stimulus).
PlacedSpeech PlaceSpeech(const BuildContext& ctx, const PlannedStimulus& s) {
  const TokenTimeline& video_tl = ctx.timelines.at(s.video_token);
  const TokenTimeline& audio_tl = ctx.timelines.at(s.audio_token);
  const Audio& speech = audio_tl.speech.audio;
  const int rate = speech.sample_rate;
  PlacedSpeech p;
  p.start = static_cast<long long>(video_tl.speech_start);
  if (s.mcgurk) {
    const bool onset = ctx.design.mcgurk_alignment == McGurkAlignment::kVowelOnset;
    const double la = onset ? audio_tl.landmarks.first_vowel_onset_s : audio_tl.landmarks.release_s;
    const double lv = onset ? video_tl.landmarks.first_vowel_onset_s : video_tl.landmarks.release_s;
    p.start += std::llround((lv - la) * rate) + std::llround(s.asynchrony_ms * 1e-3 * rate);
    p.shift_ms = double(p.start - static_cast<long long>(video_tl.speech_start)) * 1e3 / rate;
  }
  const long long length = static_cast<long long>(speech.samples.size());
  const long long timeline = static_cast<long long>(video_tl.samples);
  const long long cut_front = std::max(0LL, -p.start);
  const long long cut_back = std::max(0LL, p.start + length - timeline);
  for (const auto& seg : audio_tl.active) {
    if (seg.begin < cut_front || seg.end > length - cut_back)
      throw core::InputError("stimulus '" + s.id + "': the speech of '" + s.audio_token +
                             "' shifted by " + std::to_string(p.shift_ms) +
                             " ms does not fit in the video of '" + s.video_token +
                             "' (increase noise.lead_in_s / lead_out_s)");
    p.active.push_back({seg.begin - cut_front, seg.end - cut_front});
  }
  p.kept.sample_rate = rate;
  p.kept.samples.assign(speech.samples.begin() + cut_front, speech.samples.end() - cut_back);
  p.start += cut_front;
  return p;
}

/// Mixes one variant at its SNR and writes its WAV; with checks, also its clean speech through
/// each container's audio path.
void MixVariant(BuildContext& ctx, AudioVariant& v) {
  const PlannedStimulus& s = *v.plan;
  const StimulusDesign& design = ctx.design;
  const TokenTimeline& video_tl = ctx.timelines.at(s.video_token);
  const Audio& speech = ctx.timelines.at(s.audio_token).speech.audio;
  const int rate = speech.sample_rate;
  const PlacedSpeech placed = PlaceSpeech(ctx, s);
  v.intended_shift_ms = placed.shift_ms;
  // The noise covers the whole timeline: lead-in, the speech, lead-out (MixAtSnr measures
  // P_noise over all of it: the SNR of docs/STIMULI.md).
  const auto timeline = static_cast<long long>(video_tl.samples);
  const std::vector<float> noise =
      design.noise.kind == NoiseKind::kSpeechShaped
          ? SpeechShapedNoise(speech, static_cast<std::int64_t>(timeline), s.noise_seed)
          : WhiteNoise(static_cast<std::int64_t>(timeline), s.noise_seed);
  MixOptions mo;
  mo.snr_db = s.snr_db;
  mo.policy = design.noise.level_policy;
  mo.level_dbfs = design.noise.level_dbfs;
  mo.lead_in_s = double(placed.start) / rate;
  mo.lead_out_s =
      double(timeline - placed.start - static_cast<long long>(placed.kept.samples.size())) / rate;
  // The fade stays in the noise-only lead-in and lead-out (shorter when a shift ate them).
  mo.ramp_s = std::min({design.noise.ramp_s, mo.lead_in_s, mo.lead_out_s});
  v.ramp_s = mo.ramp_s;
  v.mix = MixAtSnr(placed.kept, placed.active, noise, mo);
  if (v.mix.mixture.samples.size() != video_tl.samples)
    throw core::Error("stimulus '" + s.id + "': mixture of " +
                      std::to_string(v.mix.mixture.samples.size()) + " samples, expected " +
                      std::to_string(video_tl.samples));
  v.wav = "audio/" + v.key + ".wav";
  WriteWav(ctx.root / v.wav, v.mix.mixture);
  if (ctx.options.check) {
    const auto c0 = Clock::now();
    v.delivered_speech = DeliveredSpeech(v.mix, design.containers, ctx.fps(), video_tl.frames);
    ctx.counters.check_ns += Nanoseconds(c0, Clock::now());
  }
}

}  // namespace

AudioVariants MixAudioVariants(BuildContext& ctx) {
  AudioVariants variants = PlanAudioVariants(ctx.plan);
  std::atomic<int> done{0};
  core::Progress progress("mix audio", static_cast<long long>(variants.list.size()),
                          ctx.options.quiet);
  RunJobs(static_cast<int>(variants.list.size()), ctx.options.threads, &progress, &done,
          [&](int i) {
            MixVariant(ctx, variants.list[i]);
            ++done;
          });
  progress.Finish();
  return variants;
}

}  // namespace plavis::stimuli
