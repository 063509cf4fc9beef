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

namespace plavis::stimuli {
namespace {

using Clock = std::chrono::steady_clock;
using Json = core::Json;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Runs `count` jobs on `threads` workers; the calling thread draws the progress bar. The
/// first exception of a job is rethrown once every worker has stopped.
void RunJobs(int count, int threads, core::Progress* progress, std::atomic<int>* done_counter,
             const std::function<void(int)>& job, RecordingSource* source = nullptr) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= count) return;
      {
        std::lock_guard lock(error_mutex);
        if (error) return;
      }
      try {
        job(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        return;
      }
    }
  };
  std::atomic<int> running{0};
  auto worker = [&] {
    work();
    if (source) source->ReleaseThread();
    --running;
  };
  std::vector<std::thread> pool;
  const int n = std::max(1, std::min(threads, count));
  running = n;
  for (int t = 0; t < n; ++t) pool.emplace_back(worker);
  // Until every worker has stopped (all jobs done, or a job failed and the others stopped).
  while (running.load() > 0) {
    if (progress) progress->Update(done_counter->load());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& t : pool) t.join();
  if (progress) progress->Update(done_counter->load());
  if (error) std::rethrow_exception(error);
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

}  // namespace

VcvLandmarks LandmarksFromLabels(const corpora::TextGrid& labels, const std::string& token) {
  const corpora::Tier* tier = labels.Find("phones");
  if (!tier) throw core::InputError("token '" + token + "': its labels have no tier 'phones'");
  std::vector<const corpora::Interval*> phones;
  for (const auto& iv : tier->intervals)
    if (!IsSilenceLabel(iv.text)) phones.push_back(&iv);
  if (phones.size() != 3)
    throw core::InputError("token '" + token + "': expected 3 labelled phones (V C V), got " +
                           std::to_string(phones.size()));
  return {phones[0]->xmin, phones[2]->xmin};
}

VcvLandmarks LandmarksFromEnvelope(const Audio& audio) {
  const int rate = audio.sample_rate;
  const int win = std::max(1, rate / 100), hop = std::max(1, rate / 200);
  std::vector<double> env;
  for (std::size_t start = 0; start + win <= audio.samples.size(); start += hop) {
    double e = 0;
    for (int i = 0; i < win; ++i) e += double(audio.samples[start + i]) * audio.samples[start + i];
    env.push_back(std::sqrt(e / win));
  }
  if (env.size() < 20) throw core::InputError("envelope landmarks: audio shorter than 0.1 s");
  // The consonant is the frame with the deepest dip between two louder parts: the largest
  // min(max before, max after) / level. The vowels are the maxima on either side of it.
  const int n = static_cast<int>(env.size());
  std::vector<double> before(n), after(n);
  for (int i = 0; i < n; ++i) before[i] = std::max(env[i], i > 0 ? before[i - 1] : 0.0);
  for (int i = n - 1; i >= 0; --i) after[i] = std::max(env[i], i + 1 < n ? after[i + 1] : 0.0);
  const double floor = 1e-9 * after[0];
  int dip = -1;
  double best = 0;
  for (int i = 1; i + 1 < n; ++i) {
    const double score = std::min(before[i], after[i]) / (env[i] + floor);
    if (score > best) {
      best = score;
      dip = i;
    }
  }
  if (dip < 0 || best < 2) throw core::InputError("envelope landmarks: no consonant dip found");
  const int p1 = static_cast<int>(std::max_element(env.begin(), env.begin() + dip) - env.begin());
  const int p2 = static_cast<int>(std::max_element(env.begin() + dip, env.end()) - env.begin());
  int release = dip;
  while (release < p2 && env[release] < 0.5 * env[p2]) ++release;
  int onset = 0;
  while (onset < p1 && env[onset] < 0.5 * env[p1]) ++onset;
  // Frame centres.
  auto t = [&](int i) { return (i * hop + win / 2.0) / rate; };
  return {t(onset), t(release)};
}

SetBuildSummary BuildStimulusSet(const StimulusDesign& design, RecordingSource& source,
                                 const std::filesystem::path& out, const SetBuildOptions& options) {
  const auto t_start = Clock::now();
  SetBuildSummary summary;
  core::PrepareOutputParent(out);
  const std::vector<PlannedStimulus> plan = PlanStimuli(design);
  const double fps = design.fps;

  // 1. Speech of every token needed, and its timeline.
  std::map<std::string, TokenTimeline> timelines;
  for (const auto& token : design.NeededTokens()) {
    TokenTimeline tl;
    tl.speech = source.Speech(token);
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
    const double duration =
        design.noise.lead_in_s + double(a.samples.size()) / a.sample_rate + design.noise.lead_out_s;
    // A whole number of natural frames too (fps / natural_fps frames each).
    const int step = static_cast<int>(std::lround(fps / design.natural_fps));
    tl.frames = static_cast<int>(std::ceil(duration * fps / step - 1e-9)) * step;
    // The timeline is exactly frames / fps long; the sample count rounds it to the nearest
    // sample (exact when the rate is a multiple of fps, as 22 050 / 50 and 48 000 / 50).
    tl.samples = static_cast<std::size_t>(std::llround(tl.frames * double(a.sample_rate) / fps));
    tl.speech_start =
        static_cast<std::size_t>(std::llround(design.noise.lead_in_s * a.sample_rate));
    timelines.emplace(token, std::move(tl));
  }

  core::AtomicDirectory dir(out);
  const std::filesystem::path root = dir.staging();
  std::filesystem::create_directories(root / "audio");
  for (const auto& c : design.conditions) std::filesystem::create_directories(root / c.name);

  // 2. Videos: each (condition, video token, container) rendered once and encoded once.
  struct VideoJob {
    const ConditionSpec* condition;
    std::string key;    ///< the token, or for nil the length ("frames:N"): one still per length
    std::string token;  ///< a token of that key
    std::string container;
    std::optional<EncodedVideo> video;
  };
  auto video_key = [&](const std::string& condition, const std::string& token) {
    for (const auto& c : design.conditions)
      if (c.name == condition && c.kind == ConditionSpec::Kind::kNil)
        return "frames:" + std::to_string(timelines.at(token).frames);
    return token;
  };
  std::vector<VideoJob> video_jobs;
  std::vector<std::string> video_tokens;
  for (const auto& s : plan)
    if (std::find(video_tokens.begin(), video_tokens.end(), s.video_token) == video_tokens.end())
      video_tokens.push_back(s.video_token);
  if (design.crossfade && std::find(video_tokens.begin(), video_tokens.end(),
                                    design.crossfade_token) == video_tokens.end())
    video_tokens.push_back(design.crossfade_token);
  for (const auto& c : design.conditions)
    for (const auto& t : video_tokens)
      for (const auto& k : design.containers) {
        const std::string key = video_key(c.name, t);
        const bool known =
            std::any_of(video_jobs.begin(), video_jobs.end(), [&](const VideoJob& j) {
              return j.condition == &c && j.key == key && j.container == k;
            });
        if (!known) video_jobs.push_back({&c, key, t, k, std::nullopt});
      }

  // The cross-fade needs the natural and plf frames of one token: kept from the render.
  std::mutex frames_mutex;
  std::map<std::string, std::vector<core::Image>> crossfade_frames;  // by condition kind
  int frame_w = 0, frame_h = 0;
  std::atomic<int> done{0};
  std::atomic<long long> render_ns{0}, encode_ns{0}, frames_rendered{0};
  std::atomic<long long> natural_ns{0}, plf_ns{0}, natural_frames{0}, plf_frames{0},
      encoded_frames{0};
  {
    core::Progress progress("render + encode videos", static_cast<long long>(video_jobs.size()),
                            options.quiet);
    // Frames of a (condition, token) are rendered once for all containers.
    std::map<std::pair<std::string, std::string>, std::vector<int>> groups;
    for (int i = 0; i < static_cast<int>(video_jobs.size()); ++i)
      groups[{video_jobs[i].condition->name, video_jobs[i].key}].push_back(i);
    std::vector<std::vector<int>> group_list;
    for (auto& [k, v] : groups) group_list.push_back(v);
    std::mutex size_mutex;
    RunJobs(
        static_cast<int>(group_list.size()), options.threads, &progress, &done,
        [&](int g) {
          const auto& first = video_jobs[group_list[g][0]];
          const TokenTimeline& tl = timelines.at(first.token);
          const double t0 = -design.noise.lead_in_s;
          const bool natural = first.condition->kind == ConditionSpec::Kind::kNatural;
          const double cfps = natural ? design.natural_fps : fps;
          const int cframes =
              natural ? tl.frames / static_cast<int>(std::lround(fps / cfps)) : tl.frames;
          const auto r0 = Clock::now();
          std::vector<core::Image> frames;
          if (first.condition->kind == ConditionSpec::Kind::kNil) {
            const auto [w, h] = source.FrameSize();
            frames.assign(tl.frames, NeutralFrame(w, h));
          } else {
            frames = source.Video(first.token, *first.condition, t0, cframes, cfps);
            if (static_cast<int>(frames.size()) != cframes)
              throw core::Error("recording source returned " + std::to_string(frames.size()) +
                                " frames for '" + first.token + "', expected " +
                                std::to_string(cframes));
            frames_rendered += cframes;
          }
          const auto r1 = Clock::now();
          const long long dt =
              std::chrono::duration_cast<std::chrono::nanoseconds>(r1 - r0).count();
          if (natural) {
            natural_ns += dt;
            natural_frames += cframes;
          } else if (first.condition->kind == ConditionSpec::Kind::kPointLight) {
            plf_ns += dt;
            plf_frames += cframes;
          }
          {
            std::lock_guard lock(size_mutex);
            if (frame_w == 0) {
              frame_w = frames[0].width;
              frame_h = frames[0].height;
            }
          }
          for (int i : group_list[g]) {
            auto& job = video_jobs[i];
            VideoEncoder encoder(ToContainer(job.container), frames[0].width, frames[0].height,
                                 Rational{static_cast<int>(cfps), 1}, VideoOptions{});
            for (const auto& f : frames) encoder.Add(f);
            job.video = encoder.Finish();
            encoded_frames += static_cast<long long>(frames.size());
          }
          const auto r2 = Clock::now();
          render_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(r1 - r0).count();
          encode_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(r2 - r1).count();
          if (design.crossfade && first.token == design.crossfade_token &&
              first.condition->kind != ConditionSpec::Kind::kNil) {
            std::lock_guard lock(frames_mutex);
            crossfade_frames[first.condition->kind == ConditionSpec::Kind::kNatural
                                 ? "natural"
                                 : first.condition->name] = std::move(frames);
          }
          done += static_cast<int>(group_list[g].size());
        },
        &source);
    progress.Finish();
  }
  summary.videos_encoded = static_cast<int>(video_jobs.size());
  summary.frames_rendered = static_cast<int>(frames_rendered.load());
  summary.render_seconds = render_ns.load() * 1e-9;
  summary.natural_frames = static_cast<int>(natural_frames.load());
  summary.plf_frames = static_cast<int>(plf_frames.load());
  summary.natural_seconds = natural_ns.load() * 1e-9;
  summary.plf_seconds = plf_ns.load() * 1e-9;
  summary.encoded_frames = static_cast<int>(encoded_frames.load());
  summary.encode_seconds = encode_ns.load() * 1e-9;
  auto find_video = [&](const std::string& condition, const std::string& token,
                        const std::string& container) -> const EncodedVideo& {
    const std::string key = video_key(condition, token);
    for (const auto& j : video_jobs)
      if (j.condition->name == condition && j.key == key && j.container == container)
        return *j.video;
    throw core::Error("internal: no video for " + condition + "/" + token);
  };

  // 3. Audio variants: one mixture per (audio token, video token, asynchrony, SNR), shared by
  //    every visual condition, written as WAV.
  std::vector<AudioVariant> variants;
  std::map<std::string, int> variant_of_key;
  for (const auto& s : plan) {
    const std::string key = AudioKey(s);
    if (variant_of_key.count(key)) continue;
    variant_of_key[key] = static_cast<int>(variants.size());
    AudioVariant v;
    v.key = key;
    v.plan = &s;
    variants.push_back(std::move(v));
  }
  std::atomic<long long> mux_ns{0}, check_ns{0};
  {
    done = 0;
    core::Progress progress("mix audio", static_cast<long long>(variants.size()), options.quiet);
    RunJobs(static_cast<int>(variants.size()), options.threads, &progress, &done, [&](int i) {
      AudioVariant& v = variants[i];
      const PlannedStimulus& s = *v.plan;
      const TokenTimeline& video_tl = timelines.at(s.video_token);
      const TokenTimeline& audio_tl = timelines.at(s.audio_token);
      const Audio& speech = audio_tl.speech.audio;
      const int rate = speech.sample_rate;
      // Place the audio token's speech on the video token's timeline. Congruent: at the
      // lead-in. McGurk: so that its landmark falls on the video token's landmark (sample
      // accurate), then moved by the asynchrony.
      long long start = static_cast<long long>(video_tl.speech_start);
      if (s.mcgurk) {
        const double la = design.mcgurk_alignment == McGurkAlignment::kVowelOnset
                              ? audio_tl.landmarks.first_vowel_onset_s
                              : audio_tl.landmarks.release_s;
        const double lv = design.mcgurk_alignment == McGurkAlignment::kVowelOnset
                              ? video_tl.landmarks.first_vowel_onset_s
                              : video_tl.landmarks.release_s;
        start += std::llround((lv - la) * rate) + std::llround(s.asynchrony_ms * 1e-3 * rate);
        v.intended_shift_ms =
            double(start - static_cast<long long>(video_tl.speech_start)) * 1e3 / rate;
      }
      // The recording's silent head or tail may be cut where the shift pushes it out of the
      // video's timeline; its labelled (active) speech may not.
      const long long length = static_cast<long long>(speech.samples.size());
      const long long timeline = static_cast<long long>(video_tl.samples);
      const long long cut_front = std::max(0LL, -start);
      const long long cut_back = std::max(0LL, start + length - timeline);
      std::vector<Segment> active;
      for (const auto& seg : audio_tl.active) {
        if (seg.begin < cut_front || seg.end > length - cut_back)
          throw core::InputError("stimulus '" + s.id + "': the speech of '" + s.audio_token +
                                 "' shifted by " + std::to_string(v.intended_shift_ms) +
                                 " ms does not fit in the video of '" + s.video_token +
                                 "' (increase noise.lead_in_s / lead_out_s)");
        active.push_back({seg.begin - cut_front, seg.end - cut_front});
      }
      Audio kept;
      kept.sample_rate = rate;
      kept.samples.assign(speech.samples.begin() + cut_front, speech.samples.end() - cut_back);
      start += cut_front;
      // The noise covers the whole timeline: lead-in, the speech, lead-out (MixAtSnr measures
      // P_noise over all of it, SPEC.md 6).
      const std::vector<float> noise =
          design.noise.kind == "speech-shaped"
              ? SpeechShapedNoise(speech, static_cast<std::int64_t>(video_tl.samples), s.noise_seed)
              : WhiteNoise(static_cast<std::int64_t>(video_tl.samples), s.noise_seed);
      MixOptions mo;
      mo.snr_db = s.snr_db;
      mo.policy = ToPolicy(design.noise.level_policy);
      mo.level_dbfs = design.noise.level_dbfs;
      mo.lead_in_s = double(start) / rate;
      mo.lead_out_s = double(timeline - start - static_cast<long long>(kept.samples.size())) / rate;
      // The fade stays in the noise-only lead-in and lead-out (shorter when a shift ate them).
      mo.ramp_s = std::min({design.noise.ramp_s, mo.lead_in_s, mo.lead_out_s});
      v.ramp_s = mo.ramp_s;
      v.mix = MixAtSnr(kept, active, noise, mo);
      if (v.mix.mixture.samples.size() != video_tl.samples)
        throw core::Error("stimulus '" + s.id + "': mixture of " +
                          std::to_string(v.mix.mixture.samples.size()) + " samples, expected " +
                          std::to_string(video_tl.samples));
      v.wav = "audio/" + v.key + ".wav";
      WriteWav(root / v.wav, v.mix.mixture);
      if (options.check) {
        const auto c0 = Clock::now();
        v.delivered_speech = DeliveredSpeech(v.mix, design.containers, fps, video_tl.frames);
        check_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - c0).count();
      }
      ++done;
    });
    progress.Finish();
  }

  // 4. Every file: the condition's encoded video muxed with the variant's audio, then checked.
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
  std::vector<FileRow> rows;
  std::set<std::string> decoded_streams;
  for (const auto& s : plan)
    for (const auto& k : design.containers) {
      const bool first =
          decoded_streams
              .insert(s.condition + "/" + video_key(s.condition, s.video_token) + "/" + k)
              .second;
      rows.push_back({&s,
                      k,
                      s.condition + "/" + s.id + "." + k,  // the design's names are the extensions
                      &variants[variant_of_key.at(AudioKey(s))],
                      first,
                      {},
                      {},
                      {}});
    }
  {
    done = 0;
    core::Progress progress("mux + check files", static_cast<long long>(rows.size()),
                            options.quiet);
    RunJobs(static_cast<int>(rows.size()), options.threads, &progress, &done, [&](int i) {
      FileRow& r = rows[i];
      const Audio& audio = r.variant->mix.mixture;
      AudioInput input{audio.samples.data(), audio.samples.size(), audio.sample_rate, 0.0};
      const auto m0 = Clock::now();
      WriteStimulus(root / r.file, find_video(r.plan->condition, r.plan->video_token, r.container),
                    &input, AudioOptions{});
      const auto m1 = Clock::now();
      if (options.check) {
        DecodeOptions decode;
        decode.decode_video = r.decode_video;
        decode.keep_audio = true;
        r.check = DecodeBack(root / r.file, &input, decode);
        const Audio decoded{r.check.audio_sample_rate, std::move(r.check.audio)};
        r.check.audio = {};
        r.delivered = MeasureDeliveredSnr(r.variant->mix, decoded,
                                          r.variant->delivered_speech.at(r.container));
      }
      r.sha256 = Sha256Hex(root / r.file);
      const auto m2 = Clock::now();
      mux_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(m1 - m0).count();
      check_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(m2 - m1).count();
      ++done;
    });
    progress.Finish();
  }
  summary.mux_seconds = mux_ns.load() * 1e-9;
  summary.check_seconds = check_ns.load() * 1e-9;

  // 5. The cross-fade natural → plf of one utterance, with its clean speech.
  Json crossfade = nullptr;
  Json preview = nullptr;
  if (design.crossfade && crossfade_frames.count("natural")) {
    std::string plf_name;
    for (const auto& c : design.conditions)
      if (c.kind == ConditionSpec::Kind::kPointLight && crossfade_frames.count(c.name)) {
        plf_name = c.name;
        break;
      }
    if (!plf_name.empty()) {
      const auto& a = crossfade_frames.at("natural");
      const auto& b = crossfade_frames.at(plf_name);
      const TokenTimeline& tl = timelines.at(design.crossfade_token);
      Audio clean;
      clean.sample_rate = tl.speech.audio.sample_rate;
      clean.samples.assign(tl.samples, 0.0f);
      std::copy(tl.speech.audio.samples.begin(), tl.speech.audio.samples.end(),
                clean.samples.begin() + tl.speech_start);
      // Natural alone for the first quarter, a linear fade over the middle half, point-light
      // alone for the last quarter; at the point-light's rate (each natural frame held for
      // fps / natural_fps frames).
      const int n = static_cast<int>(b.size());
      const int hold = std::max<int>(1, n / static_cast<int>(a.size()));
      if (a[0].width != b[0].width || a[0].height != b[0].height)
        throw core::InputError("cross-fade: the natural and " + plf_name +
                               " frames differ in size; set \"crossfade\": false");
      for (const auto& k : design.containers) {
        VideoEncoder encoder(ToContainer(k), b[0].width, b[0].height,
                             Rational{static_cast<int>(fps), 1}, VideoOptions{});
        for (int f = 0; f < n; ++f) {
          const double w = std::clamp((double(f) / std::max(1, n - 1) - 0.25) / 0.5, 0.0, 1.0);
          const core::Image& na = a[std::min<std::size_t>(f / hold, a.size() - 1)];
          core::Image img(b[f].width, b[f].height);
          for (std::size_t p = 0; p < img.pixels.size(); ++p) {
            auto mixc = [&](std::uint8_t x, std::uint8_t y) {
              return static_cast<std::uint8_t>(std::lround((1 - w) * x + w * y));
            };
            img.pixels[p] = {mixc(na.pixels[p].r, b[f].pixels[p].r),
                             mixc(na.pixels[p].g, b[f].pixels[p].g),
                             mixc(na.pixels[p].b, b[f].pixels[p].b)};
          }
          encoder.Add(img);
        }
        const std::string file = "crossfade-natural-" + plf_name + "." + k;
        AudioInput input{clean.samples.data(), clean.samples.size(), clean.sample_rate, 0.0};
        WriteStimulus(root / file, encoder.Finish(), &input, AudioOptions{});
        ++summary.crossfade_files;
        crossfade[k] = {{"file", file},
                        {"token", design.crossfade_token},
                        {"from", "natural"},
                        {"to", plf_name},
                        {"fade", "natural for the first quarter, linear over the middle half"},
                        {"sha256", Sha256Hex(root / file)}};
      }
      // A picture of the set for people: the middle frame of the utterance, natural | plf.
      const core::Image& pb = b[n / 2];
      const core::Image& pa = a[std::min<std::size_t>((n / 2) / hold, a.size() - 1)];
      core::Image sheet(pa.width + pb.width, std::max(pa.height, pb.height));
      for (int y = 0; y < pa.height; ++y)
        for (int x = 0; x < pa.width; ++x) sheet.at(x, y) = pa.at(x, y);
      for (int y = 0; y < pb.height; ++y)
        for (int x = 0; x < pb.width; ++x) sheet.at(pa.width + x, y) = pb.at(x, y);
      core::WritePng(root / "preview.png", sheet);
      preview = "preview.png";
    }
  }

  // 6. The manifest.
  Json files = Json::array();
  std::string tsv;  // the same columns as the JSON, header from the first row

  std::string worst_delivered;  // the file of max_delivered_snr_error_db
  for (const auto& r : rows) {
    const PlannedStimulus& s = *r.plan;
    const Mix& mix = r.variant->mix;
    const double err = std::abs(mix.achieved_snr_db - s.snr_db);
    summary.max_snr_error_db = std::max(summary.max_snr_error_db, err);
    const double delivered_err = std::abs(r.delivered.snr_db - s.snr_db);
    if (options.check && delivered_err >= summary.max_delivered_snr_error_db) {
      summary.max_delivered_snr_error_db = delivered_err;
      worst_delivered = r.file;
    }
    Json j;
    j["file"] = r.file;
    j["id"] = s.id;
    j["condition"] = s.condition;
    j["container"] = r.container;
    j["audio_token"] = s.audio_token;
    j["video_token"] = s.video_token;
    j["vowel"] = s.vowel;
    j["audio_consonant"] = s.audio_consonant;
    j["video_consonant"] = s.video_consonant;
    j["mcgurk"] = s.mcgurk;
    j["snr_db"] = s.snr_db;
    j["achieved_snr_db"] = mix.achieved_snr_db;
    j["quantised_snr_db"] = mix.quantised_snr_db;
    j["delivered_snr_db"] = options.check ? Json(r.delivered.snr_db) : Json(nullptr);
    j["delivered_speech_change_db"] =
        options.check ? Json(r.delivered.speech_change_db) : Json(nullptr);
    j["delivered_noise_change_db"] =
        options.check ? Json(r.delivered.noise_change_db) : Json(nullptr);
    j["speech_gain"] = mix.speech_gain;
    j["noise_gain"] = mix.noise_gain;
    j["peak_dbfs"] = mix.peak_dbfs;
    j["noise_kind"] = design.noise.kind;
    j["noise_seed"] = s.noise_seed;
    j["level_policy"] = design.noise.level_policy;
    j["level_dbfs"] = design.noise.level_dbfs;
    j["lead_in_s"] = design.noise.lead_in_s;
    j["lead_out_s"] = design.noise.lead_out_s;
    j["ramp_s"] = r.variant->ramp_s;
    j["asynchrony_ms"] = s.asynchrony_ms;
    j["audio_shift_ms"] = r.variant->intended_shift_ms;
    const bool natural_condition = std::any_of(
        design.conditions.begin(), design.conditions.end(), [&](const ConditionSpec& c) {
          return c.name == s.condition && c.kind == ConditionSpec::Kind::kNatural;
        });
    const double cfps = natural_condition ? design.natural_fps : fps;
    const int frames =
        timelines.at(s.video_token).frames / static_cast<int>(std::lround(fps / cfps));
    j["fps"] = cfps;
    j["frames"] = frames;
    if (options.check) {
      j["video_duration_s"] = r.check.video_duration_s;
      j["audio_duration_s"] = r.check.audio_duration_s;
      j["intended_av_offset_ms"] = 0.0;
      j["measured_av_offset_ms"] = r.check.av_offset_s * 1e3;
      j["video_check"] = r.decode_video ? "decoded" : "demuxed";
      summary.max_av_offset_error_ms =
          std::max(summary.max_av_offset_error_ms, std::abs(r.check.av_offset_s * 1e3));
      summary.max_duration_mismatch_frames =
          std::max(summary.max_duration_mismatch_frames,
                   std::abs(r.check.video_duration_s - r.check.audio_duration_s) * cfps);
      if (r.check.video_frames != frames)
        throw core::Error(r.file + ": decoded " + std::to_string(r.check.video_frames) +
                          " frames, wrote " + std::to_string(frames));
    } else {
      j["video_duration_s"] = nullptr;
      j["audio_duration_s"] = nullptr;
      j["intended_av_offset_ms"] = 0.0;
      j["measured_av_offset_ms"] = nullptr;
      j["video_check"] = nullptr;
    }
    j["wav"] = r.variant->wav;
    j["sha256"] = r.sha256;
    files.push_back(j);
    if (tsv.empty()) {
      for (const auto& [k, v] : j.items()) tsv += (tsv.empty() ? "" : "\t") + k;
      tsv += "\n";
    }
    std::string line;
    for (const auto& [k, v] : j.items()) {
      if (!line.empty()) line += '\t';
      line += v.is_string() ? v.get<std::string>() : v.is_null() ? "NA" : v.dump();
    }
    tsv += line + "\n";
  }
  summary.files = static_cast<int>(rows.size());
  summary.wav_files = static_cast<int>(variants.size());
  Json manifest;
  manifest["format"] = "plavis-stimulus-set/1";
  manifest["design"] = DesignToJson(design);
  manifest["source"] = source.Describe();
  manifest["frame_size"] = {frame_w, frame_h};
  manifest["files"] = files;
  manifest["crossfade"] = crossfade;
  manifest["preview"] = preview;
  manifest["checks"] = {
      {"max_snr_error_db", summary.max_snr_error_db},
      {"max_delivered_snr_error_db",
       options.check ? Json(summary.max_delivered_snr_error_db) : Json(nullptr)},
      {"max_av_offset_error_ms",
       options.check ? Json(summary.max_av_offset_error_ms) : Json(nullptr)},
      {"max_duration_mismatch_frames",
       options.check ? Json(summary.max_duration_mismatch_frames) : Json(nullptr)}};
  core::WriteFileAtomically(root / "manifest.tsv", tsv);
  core::WriteFileAtomically(root / "manifest.json", manifest.dump(2) + "\n");
  core::WriteFileAtomically(root / "design.json", DesignToJson(design).dump(2) + "\n");
  if (summary.max_snr_error_db > 0.05)
    throw core::Error("achieved SNR differs from the target by " +
                      std::to_string(summary.max_snr_error_db) + " dB (> 0.05 dB)");
  if (options.check && summary.max_delivered_snr_error_db > kMaxDeliveredSnrErrorDb)
    throw core::Error(worst_delivered +
                      ": the SNR of the decoded audio differs from the target by " +
                      std::to_string(summary.max_delivered_snr_error_db) + " dB (> " +
                      core::FormatNumber(kMaxDeliveredSnrErrorDb) + " dB)");
  if (options.check && summary.max_av_offset_error_ms > 2.0)
    throw core::Error("a file's measured A/V offset is " +
                      std::to_string(summary.max_av_offset_error_ms) + " ms (> 2 ms)");
  if (options.check && summary.max_duration_mismatch_frames > 1.0)
    throw core::Error("a file's audio and video durations differ by more than one frame");
  dir.Commit();
  summary.seconds = Seconds(t_start, Clock::now());
  return summary;
}

}  // namespace plavis::stimuli
