#include "stimuli/set/builder.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "core/progress.h"
#include "core/text.h"
#include "stimuli/audio/activity.h"
#include "stimuli/audio/delivered_snr.h"
#include "stimuli/audio/mix.h"
#include "stimuli/audio/noise.h"
#include "stimuli/av/decode_back.h"
#include "stimuli/av/stimulus_writer.h"
#include "stimuli/av/video_encoder.h"
#include "stimuli/set/crossfade.h"
#include "stimuli/set/job_pool.h"
#include "stimuli/set/manifest.h"
#include "stimuli/set/set_checks.h"

namespace plavis::stimuli {
namespace {

using Clock = std::chrono::steady_clock;
using Json = core::Json;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// A token's speech with its timeline: `lead_in` of silence, the speech, `lead_out`, padded to
/// a whole number of video frames.
struct TokenTimeline {
  TokenSpeech speech;
  std::vector<Segment> active;  ///< in the speech's own time
  VcvLandmarks landmarks;
  int frames = 0;
  std::size_t samples = 0;       ///< timeline length in samples (= frames / fps exactly)
  std::size_t speech_start = 0;  ///< where the speech starts on the timeline, samples
};

Container ToContainer(const std::string& c) {
  return c == "webm" ? Container::kWebm : Container::kMp4;
}

LevelPolicy ToPolicy(const std::string& p) {
  if (p == "noise") return LevelPolicy::kNoiseConstant;
  if (p == "mixture") return LevelPolicy::kMixtureConstant;
  return LevelPolicy::kSpeechConstant;
}

/// A mid-grey frame with a small dark fixation cross: the "neutral still frame" of the
/// audio-only condition (the screen shows nothing that moves with the speech).
core::Image NeutralFrame(int w, int h) {
  core::Image img(w, h, {128, 128, 128});
  const int cx = w / 2, cy = h / 2, arm = std::max(4, w / 40), half = 1;
  for (int d = -arm; d <= arm; ++d)
    for (int t = -half; t <= half; ++t) {
      img.at(cx + d, cy + t) = {40, 40, 40};
      img.at(cx + t, cy + d) = {40, 40, 40};
    }
  return img;
}

struct AudioVariant {
  std::string key;  ///< file stem in audio/, shared by every visual condition
  const PlannedStimulus* plan = nullptr;
  Mix mix;
  double intended_shift_ms = 0;  ///< McGurk: where the audio token's speech was placed relative
                                 ///< to the video token's (landmark alignment + asynchrony)
  std::string wav;
  double ramp_s = 0;  ///< the fade actually applied
  /// By container name: mix.speech_part sent through the file's audio path (DeliveredAudio),
  /// the reference of the delivered SNR; only when the files are checked.
  std::map<std::string, Audio> delivered_speech;
};

/// A mix's clean speech (speech_part) through each container's audio path, as WriteStimulus
/// would put it under a video of `frames` at `fps` (every condition's video of a token lasts
/// that long): the reference that the delivered SNR subtracts from the decoded file.
std::map<std::string, Audio> DeliveredSpeech(const Mix& mix,
                                             const std::vector<std::string>& containers, double fps,
                                             int frames) {
  const AudioInput clean{mix.speech_part.samples.data(), mix.speech_part.samples.size(),
                         mix.speech_part.sample_rate, 0.0};
  const AudioOptions options;
  std::map<std::string, Audio> out;
  for (const auto& k : containers) {
    const TrackTiming timing{ToContainer(k), Rational{static_cast<int>(std::lround(fps)), 1},
                             frames};
    out[k] = Audio{options.sample_rate, DeliveredAudio(timing, clean, options)};
  }
  return out;
}

std::string AudioKey(const PlannedStimulus& s) {
  // The id without its condition prefix.
  return s.id.substr(s.condition.size() + 1);
}

long long Nanoseconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
}

/// The worker threads' thread time and frame counts, summed over threads.
struct BuildCounters {
  std::atomic<long long> render_ns{0}, encode_ns{0}, mux_ns{0}, check_ns{0};
  std::atomic<long long> natural_ns{0}, plf_ns{0};
  std::atomic<long long> frames_rendered{0}, natural_frames{0}, plf_frames{0}, encoded_frames{0};

  void CopyTo(SetBuildSummary& s) const {
    s.frames_rendered = static_cast<int>(frames_rendered.load());
    s.render_seconds = render_ns.load() * 1e-9;
    s.natural_frames = static_cast<int>(natural_frames.load());
    s.plf_frames = static_cast<int>(plf_frames.load());
    s.natural_seconds = natural_ns.load() * 1e-9;
    s.plf_seconds = plf_ns.load() * 1e-9;
    s.encoded_frames = static_cast<int>(encoded_frames.load());
    s.encode_seconds = encode_ns.load() * 1e-9;
    s.mux_seconds = mux_ns.load() * 1e-9;
    s.check_seconds = check_ns.load() * 1e-9;
  }
};

/// What every phase reads: the design, its plan, the tokens' timelines and the staging folder;
/// and the counters they add to.
struct BuildContext {
  const StimulusDesign& design;
  const SetBuildOptions& options;
  std::vector<PlannedStimulus> plan;
  std::map<std::string, TokenTimeline> timelines;
  std::filesystem::path root;  ///< the staging folder of the set
  BuildCounters counters;

  double fps() const { return design.fps; }
  bool IsNatural(const std::string& condition) const {
    return std::any_of(design.conditions.begin(), design.conditions.end(),
                       [&](const ConditionSpec& c) {
                         return c.name == condition && c.kind == ConditionSpec::Kind::kNatural;
                       });
  }
  /// The video of a token in a condition is shared by the files of that key: the token, or for
  /// nil the length ("frames:N": one still per length).
  std::string VideoKey(const std::string& condition, const std::string& token) const {
    for (const auto& c : design.conditions)
      if (c.name == condition && c.kind == ConditionSpec::Kind::kNil)
        return "frames:" + std::to_string(timelines.at(token).frames);
    return token;
  }
};

// ---- Phase 1: the speech of every token needed, and its timeline.

TokenTimeline MakeTimeline(const StimulusDesign& design, const std::string& token,
                           TokenSpeech speech) {
  TokenTimeline tl;
  tl.speech = std::move(speech);
  const Audio& a = tl.speech.audio;
  if (a.sample_rate <= 0 || a.samples.empty())
    throw core::InputError("token '" + token + "': empty speech audio");
  if (const corpora::Tier* phones = tl.speech.labels.Find("phones")) {
    tl.active =
        ActiveFromLabels(*phones, a.sample_rate, static_cast<std::int64_t>(a.samples.size()));
    tl.landmarks = design.mcgurk_alignment == McGurkAlignment::kEnvelope
                       ? LandmarksFromEnvelope(a)
                       : LandmarksFromLabels(tl.speech.labels, token);
  } else {
    tl.active = DetectActive(a);
    tl.landmarks = LandmarksFromEnvelope(a);
  }
  const double fps = design.fps;
  const double duration =
      design.noise.lead_in_s + double(a.samples.size()) / a.sample_rate + design.noise.lead_out_s;
  // A whole number of natural frames too (fps / natural_fps frames each).
  const int step = static_cast<int>(std::lround(fps / design.natural_fps));
  tl.frames = static_cast<int>(std::ceil(duration * fps / step - 1e-9)) * step;
  // The timeline is exactly frames / fps long; the sample count rounds it to the nearest
  // sample (exact when the rate is a multiple of fps, as 22 050 / 50 and 48 000 / 50).
  tl.samples = static_cast<std::size_t>(std::llround(tl.frames * double(a.sample_rate) / fps));
  tl.speech_start = static_cast<std::size_t>(std::llround(design.noise.lead_in_s * a.sample_rate));
  return tl;
}

std::map<std::string, TokenTimeline> RecordTimelines(const StimulusDesign& design,
                                                     RecordingSource& source) {
  std::map<std::string, TokenTimeline> timelines;
  for (const auto& token : design.NeededTokens())
    timelines.emplace(token, MakeTimeline(design, token, source.Speech(token)));
  return timelines;
}

// ---- Phase 2: videos, each (condition, video token, container) rendered and encoded once.

struct VideoJob {
  const ConditionSpec* condition;
  std::string key;    ///< BuildContext::VideoKey
  std::string token;  ///< a token of that key
  std::string container;
  std::optional<EncodedVideo> video;
};

/// What the render phase leaves for the later ones.
struct RenderedVideos {
  std::vector<VideoJob> jobs;
  /// The natural and plf frames of the cross-fade's token, by condition kind ("natural") or
  /// point-light condition name.
  std::map<std::string, std::vector<core::Image>> crossfade_frames;
  int frame_width = 0, frame_height = 0;

  const EncodedVideo& Find(const BuildContext& ctx, const std::string& condition,
                           const std::string& token, const std::string& container) const {
    const std::string key = ctx.VideoKey(condition, token);
    for (const auto& j : jobs)
      if (j.condition->name == condition && j.key == key && j.container == container)
        return *j.video;
    throw core::Error("internal: no video for " + condition + "/" + token);
  }
};

std::vector<VideoJob> PlanVideoJobs(const BuildContext& ctx) {
  const StimulusDesign& design = ctx.design;
  std::vector<std::string> video_tokens;
  for (const auto& s : ctx.plan)
    if (std::find(video_tokens.begin(), video_tokens.end(), s.video_token) == video_tokens.end())
      video_tokens.push_back(s.video_token);
  if (design.crossfade && std::find(video_tokens.begin(), video_tokens.end(),
                                    design.crossfade_token) == video_tokens.end())
    video_tokens.push_back(design.crossfade_token);
  std::vector<VideoJob> jobs;
  for (const auto& c : design.conditions)
    for (const auto& t : video_tokens)
      for (const auto& k : design.containers) {
        const std::string key = ctx.VideoKey(c.name, t);
        const bool known = std::any_of(jobs.begin(), jobs.end(), [&](const VideoJob& j) {
          return j.condition == &c && j.key == key && j.container == k;
        });
        if (!known) jobs.push_back({&c, key, t, k, std::nullopt});
      }
  return jobs;
}

/// The frames of a condition's video of `job.token` (the nil condition: the still frame).
std::vector<core::Image> RenderFrames(BuildContext& ctx, RecordingSource& source,
                                      const VideoJob& job) {
  const TokenTimeline& tl = ctx.timelines.at(job.token);
  const ConditionSpec::Kind kind = job.condition->kind;
  if (kind == ConditionSpec::Kind::kNil) {
    const auto [w, h] = source.FrameSize();
    return std::vector<core::Image>(tl.frames, NeutralFrame(w, h));
  }
  const bool natural = kind == ConditionSpec::Kind::kNatural;
  const double cfps = natural ? ctx.design.natural_fps : ctx.fps();
  const int cframes =
      natural ? tl.frames / static_cast<int>(std::lround(ctx.fps() / cfps)) : tl.frames;
  const double t0 = -ctx.design.noise.lead_in_s;
  const auto r0 = Clock::now();
  std::vector<core::Image> frames = source.Video(job.token, *job.condition, t0, cframes, cfps);
  if (static_cast<int>(frames.size()) != cframes)
    throw core::Error("recording source returned " + std::to_string(frames.size()) +
                      " frames for '" + job.token + "', expected " + std::to_string(cframes));
  const long long dt = Nanoseconds(r0, Clock::now());
  ctx.counters.frames_rendered += cframes;
  (natural ? ctx.counters.natural_ns : ctx.counters.plf_ns) += dt;
  (natural ? ctx.counters.natural_frames : ctx.counters.plf_frames) += cframes;
  return frames;
}

/// Renders the frames of one (condition, key) and encodes them for each of its containers.
void RenderAndEncodeGroup(BuildContext& ctx, RecordingSource& source, const std::vector<int>& group,
                          RenderedVideos& videos, std::mutex& mutex) {
  const VideoJob& first = videos.jobs[group[0]];
  const bool natural = first.condition->kind == ConditionSpec::Kind::kNatural;
  const double cfps = natural ? ctx.design.natural_fps : ctx.fps();
  const auto r0 = Clock::now();
  std::vector<core::Image> frames = RenderFrames(ctx, source, first);
  const auto r1 = Clock::now();
  {
    std::lock_guard lock(mutex);
    if (videos.frame_width == 0) {
      videos.frame_width = frames[0].width;
      videos.frame_height = frames[0].height;
    }
  }
  for (int i : group) {
    VideoJob& job = videos.jobs[i];
    VideoEncoder encoder(ToContainer(job.container), frames[0].width, frames[0].height,
                         Rational{static_cast<int>(cfps), 1}, VideoOptions{});
    for (const auto& f : frames) encoder.Add(f);
    job.video = encoder.Finish();
    ctx.counters.encoded_frames += static_cast<long long>(frames.size());
  }
  const auto r2 = Clock::now();
  ctx.counters.render_ns += Nanoseconds(r0, r1);
  ctx.counters.encode_ns += Nanoseconds(r1, r2);
  if (ctx.design.crossfade && first.token == ctx.design.crossfade_token &&
      first.condition->kind != ConditionSpec::Kind::kNil) {
    std::lock_guard lock(mutex);
    videos.crossfade_frames[natural ? "natural" : first.condition->name] = std::move(frames);
  }
}

RenderedVideos RenderAndEncodeVideos(BuildContext& ctx, RecordingSource& source) {
  RenderedVideos videos;
  videos.jobs = PlanVideoJobs(ctx);
  // Frames of a (condition, key) are rendered once for all containers.
  std::map<std::pair<std::string, std::string>, std::vector<int>> groups;
  for (int i = 0; i < static_cast<int>(videos.jobs.size()); ++i)
    groups[{videos.jobs[i].condition->name, videos.jobs[i].key}].push_back(i);
  std::vector<std::vector<int>> group_list;
  for (auto& [k, v] : groups) group_list.push_back(v);
  std::mutex mutex;
  std::atomic<int> done{0};
  core::Progress progress("render + encode videos", static_cast<long long>(videos.jobs.size()),
                          ctx.options.quiet);
  RunJobs(
      static_cast<int>(group_list.size()), ctx.options.threads, &progress, &done,
      [&](int g) {
        RenderAndEncodeGroup(ctx, source, group_list[g], videos, mutex);
        done += static_cast<int>(group_list[g].size());
      },
      [&] { source.ReleaseThread(); });
  progress.Finish();
  return videos;
}

// ---- Phase 3: audio variants, one mixture per (audio token, video token, asynchrony, SNR),
//      shared by every visual condition, written as WAV.

struct AudioVariants {
  std::vector<AudioVariant> list;
  std::map<std::string, int> index_of_key;
};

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
  // P_noise over all of it, SPEC.md 6).
  const auto timeline = static_cast<long long>(video_tl.samples);
  const std::vector<float> noise =
      design.noise.kind == "speech-shaped"
          ? SpeechShapedNoise(speech, static_cast<std::int64_t>(timeline), s.noise_seed)
          : WhiteNoise(static_cast<std::int64_t>(timeline), s.noise_seed);
  MixOptions mo;
  mo.snr_db = s.snr_db;
  mo.policy = ToPolicy(design.noise.level_policy);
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

// ---- Phase 4: every file, the condition's encoded video muxed with the variant's audio, then
//      checked.

struct FileRow {
  const PlannedStimulus* plan;
  std::string container;
  std::string file;
  const AudioVariant* variant;
  bool decode_video;  ///< the first file of its video stream: decoded; the others demuxed
  DecodeReport check;
  DeliveredSnr delivered;  ///< from the decoded audio, when checked
  std::string sha256;
};

std::vector<FileRow> PlanFiles(const BuildContext& ctx, const AudioVariants& variants) {
  std::vector<FileRow> rows;
  std::set<std::string> decoded_streams;
  for (const auto& s : ctx.plan)
    for (const auto& k : ctx.design.containers) {
      const bool first =
          decoded_streams
              .insert(s.condition + "/" + ctx.VideoKey(s.condition, s.video_token) + "/" + k)
              .second;
      rows.push_back({&s,
                      k,
                      s.condition + "/" + s.id + "." + k,  // the design's names are the extensions
                      &variants.list[variants.index_of_key.at(AudioKey(s))],
                      first,
                      {},
                      {},
                      {}});
    }
  return rows;
}

void MuxAndCheckFile(BuildContext& ctx, const EncodedVideo& video, FileRow& r) {
  const Audio& audio = r.variant->mix.mixture;
  AudioInput input{audio.samples.data(), audio.samples.size(), audio.sample_rate, 0.0};
  const auto m0 = Clock::now();
  WriteStimulus(ctx.root / r.file, video, &input, AudioOptions{});
  const auto m1 = Clock::now();
  if (ctx.options.check) {
    DecodeOptions decode;
    decode.decode_video = r.decode_video;
    decode.keep_audio = true;
    r.check = DecodeBack(ctx.root / r.file, &input, decode);
    const Audio decoded{r.check.audio_sample_rate, std::move(r.check.audio)};
    r.check.audio = {};
    r.delivered =
        MeasureDeliveredSnr(r.variant->mix, decoded, r.variant->delivered_speech.at(r.container));
  }
  r.sha256 = Sha256Hex(ctx.root / r.file);
  const auto m2 = Clock::now();
  ctx.counters.mux_ns += Nanoseconds(m0, m1);
  ctx.counters.check_ns += Nanoseconds(m1, m2);
}

std::vector<FileRow> MuxAndCheckFiles(BuildContext& ctx, const RenderedVideos& videos,
                                      const AudioVariants& variants) {
  std::vector<FileRow> rows = PlanFiles(ctx, variants);
  std::atomic<int> done{0};
  core::Progress progress("mux + check files", static_cast<long long>(rows.size()),
                          ctx.options.quiet);
  RunJobs(static_cast<int>(rows.size()), ctx.options.threads, &progress, &done, [&](int i) {
    FileRow& r = rows[i];
    MuxAndCheckFile(ctx, videos.Find(ctx, r.plan->condition, r.plan->video_token, r.container), r);
    ++done;
  });
  progress.Finish();
  return rows;
}

// ---- Phase 5: the cross-fade natural → plf of one utterance, with its clean speech.

/// What the cross-fade phase adds to the manifest.
struct CrossfadeOutput {
  core::Json crossfade = nullptr;  ///< by container
  core::Json preview = nullptr;
  int files = 0;
};

/// The first point-light condition whose frames of the cross-fade token were kept, or "".
std::string CrossfadeTarget(const StimulusDesign& design, const RenderedVideos& videos) {
  for (const auto& c : design.conditions)
    if (c.kind == ConditionSpec::Kind::kPointLight && videos.crossfade_frames.count(c.name))
      return c.name;
  return "";
}

/// The token's speech alone on its timeline (silence around it).
Audio CrossfadeSpeech(const TokenTimeline& tl) {
  Audio clean;
  clean.sample_rate = tl.speech.audio.sample_rate;
  clean.samples.assign(tl.samples, 0.0f);
  std::copy(tl.speech.audio.samples.begin(), tl.speech.audio.samples.end(),
            clean.samples.begin() + tl.speech_start);
  return clean;
}

CrossfadeOutput WriteCrossfade(const BuildContext& ctx, const RenderedVideos& videos) {
  const StimulusDesign& design = ctx.design;
  CrossfadeOutput out;
  if (!design.crossfade || !videos.crossfade_frames.count("natural")) return out;
  const std::string plf_name = CrossfadeTarget(design, videos);
  if (plf_name.empty()) return out;
  const auto& a = videos.crossfade_frames.at("natural");
  const auto& b = videos.crossfade_frames.at(plf_name);
  const Audio clean = CrossfadeSpeech(ctx.timelines.at(design.crossfade_token));
  const int n = static_cast<int>(b.size());
  const int hold = std::max<int>(1, n / static_cast<int>(a.size()));
  if (a[0].width != b[0].width || a[0].height != b[0].height)
    throw core::InputError("cross-fade: the natural and " + plf_name +
                           " frames differ in size; set \"crossfade\": false");
  for (const auto& k : design.containers) {
    VideoEncoder encoder(ToContainer(k), b[0].width, b[0].height,
                         Rational{static_cast<int>(ctx.fps()), 1}, VideoOptions{});
    for (int f = 0; f < n; ++f) encoder.Add(CrossfadeFrame(a, b, f, hold));
    const std::string file = "crossfade-natural-" + plf_name + "." + k;
    AudioInput input{clean.samples.data(), clean.samples.size(), clean.sample_rate, 0.0};
    WriteStimulus(ctx.root / file, encoder.Finish(), &input, AudioOptions{});
    ++out.files;
    out.crossfade[k] = {{"file", file},
                        {"token", design.crossfade_token},
                        {"from", "natural"},
                        {"to", plf_name},
                        {"fade", "natural for the first quarter, linear over the middle half"},
                        {"sha256", Sha256Hex(ctx.root / file)}};
  }
  core::WritePng(ctx.root / "preview.png", PreviewSheet(a, b, hold));
  out.preview = "preview.png";
  return out;
}

// ---- Phase 6: the manifest, and the set's checks against the options' limits.

/// A file's manifest row. Throws core::Error when the decoded file has another number of
/// frames than was written.
ManifestRow MakeManifestRow(const BuildContext& ctx, const FileRow& r) {
  const PlannedStimulus& s = *r.plan;
  const Mix& mix = r.variant->mix;
  const NoiseSpec& noise = ctx.design.noise;
  const bool check = ctx.options.check;
  ManifestRow row;
  row.file = r.file;
  row.id = s.id;
  row.condition = s.condition;
  row.container = r.container;
  row.audio_token = s.audio_token;
  row.video_token = s.video_token;
  row.vowel = s.vowel;
  row.audio_consonant = s.audio_consonant;
  row.video_consonant = s.video_consonant;
  row.mcgurk = s.mcgurk;
  row.snr_db = s.snr_db;
  row.achieved_snr_db = mix.achieved_snr_db;
  row.quantised_snr_db = mix.quantised_snr_db;
  if (check) {
    row.delivered_snr_db = r.delivered.snr_db;
    row.delivered_speech_change_db = r.delivered.speech_change_db;
    row.delivered_noise_change_db = r.delivered.noise_change_db;
  }
  row.speech_gain = mix.speech_gain;
  row.noise_gain = mix.noise_gain;
  row.peak_dbfs = mix.peak_dbfs;
  row.noise_kind = noise.kind;
  row.noise_seed = s.noise_seed;
  row.level_policy = noise.level_policy;
  row.level_dbfs = noise.level_dbfs;
  row.lead_in_s = noise.lead_in_s;
  row.lead_out_s = noise.lead_out_s;
  row.ramp_s = r.variant->ramp_s;
  row.asynchrony_ms = s.asynchrony_ms;
  row.audio_shift_ms = r.variant->intended_shift_ms;
  row.fps = ctx.IsNatural(s.condition) ? ctx.design.natural_fps : ctx.fps();
  row.frames =
      ctx.timelines.at(s.video_token).frames / static_cast<int>(std::lround(ctx.fps() / row.fps));
  if (check) {
    row.video_duration_s = r.check.video_duration_s;
    row.audio_duration_s = r.check.audio_duration_s;
    row.measured_av_offset_ms = r.check.av_offset_s * 1e3;
    row.video_check = r.decode_video ? "decoded" : "demuxed";
    if (r.check.video_frames != row.frames)
      throw core::Error(r.file + ": decoded " + std::to_string(r.check.video_frames) +
                        " frames, wrote " + std::to_string(row.frames));
  }
  row.wav = r.variant->wav;
  row.sha256 = r.sha256;
  return row;
}

void CopyChecks(const ManifestChecks& c, SetBuildSummary& s) {
  s.max_snr_error_db = c.max_snr_error_db;
  s.max_delivered_snr_error_db = c.max_delivered_snr_error_db.value_or(0);
  s.max_av_offset_error_ms = c.max_av_offset_error_ms.value_or(0);
  s.max_duration_mismatch_frames = c.max_duration_mismatch_frames.value_or(0);
}

}  // namespace

SetBuildSummary BuildStimulusSet(const StimulusDesign& design, RecordingSource& source,
                                 const std::filesystem::path& out, const SetBuildOptions& options) {
  options.Check();
  const auto t_start = Clock::now();
  core::PrepareOutputParent(out);
  BuildContext ctx{design, options, PlanStimuli(design), RecordTimelines(design, source), {}, {}};
  core::AtomicDirectory dir(out);
  ctx.root = dir.staging();
  std::filesystem::create_directories(ctx.root / "audio");
  for (const auto& c : design.conditions) std::filesystem::create_directories(ctx.root / c.name);

  const RenderedVideos videos = RenderAndEncodeVideos(ctx, source);
  const AudioVariants variants = MixAudioVariants(ctx);
  const std::vector<FileRow> files = MuxAndCheckFiles(ctx, videos, variants);
  const CrossfadeOutput crossfade = WriteCrossfade(ctx, videos);

  SetManifest manifest;
  for (const FileRow& r : files) manifest.rows.push_back(MakeManifestRow(ctx, r));
  std::string worst_delivered_file;
  const ManifestChecks checks = FindWorstCases(manifest.rows, options.check, &worst_delivered_file);
  manifest.design = DesignToJson(design);
  manifest.source = source.Describe();
  manifest.frame_width = videos.frame_width;
  manifest.frame_height = videos.frame_height;
  manifest.crossfade = crossfade.crossfade;
  manifest.preview = crossfade.preview;
  manifest.checks = checks;
  WriteManifest(ctx.root, manifest);
  core::WriteFileAtomically(ctx.root / "design.json", DesignToJson(design).dump(2) + "\n");
  EnforceLimits(checks, worst_delivered_file, options);
  dir.Commit();

  SetBuildSummary summary;
  summary.checked = options.check;
  summary.files = static_cast<int>(files.size());
  summary.crossfade_files = crossfade.files;
  summary.wav_files = static_cast<int>(variants.list.size());
  summary.videos_encoded = static_cast<int>(videos.jobs.size());
  ctx.counters.CopyTo(summary);
  CopyChecks(checks, summary);
  summary.seconds = Seconds(t_start, Clock::now());
  return summary;
}

core::Json BuildSummaryJson(const SetBuildSummary& s) {
  return {{"files", s.files},
          {"crossfade_files", s.crossfade_files},
          {"wav_files", s.wav_files},
          {"videos_encoded", s.videos_encoded},
          {"seconds", s.seconds},
          {"natural_frames", s.natural_frames},
          {"natural_render_s", s.natural_seconds},
          {"plf_frames", s.plf_frames},
          {"plf_render_s", s.plf_seconds},
          {"encoded_frames", s.encoded_frames},
          {"encode_s", s.encode_seconds},
          {"mux_s", s.mux_seconds},
          {"check_s", s.check_seconds},
          {"max_snr_error_db", s.max_snr_error_db},
          {"max_delivered_snr_error_db",
           s.checked ? Json(s.max_delivered_snr_error_db) : Json(nullptr)},
          {"max_av_offset_error_ms", s.max_av_offset_error_ms}};
}

}  // namespace plavis::stimuli
