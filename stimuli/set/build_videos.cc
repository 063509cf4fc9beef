// The build's video phase (build_phases.h: RenderAndEncodeVideos, WriteCrossfade): the
// conditions' frames rendered and encoded once per token, and the cross-fade.

#include <mutex>
#include <utility>

#include "core/error.h"
#include "core/progress.h"
#include "stimuli/av/decode_back.h"
#include "stimuli/set/build_phases.h"
#include "stimuli/set/crossfade.h"
#include "stimuli/set/job_pool.h"

namespace plavis::stimuli {
namespace {

using Clock = BuildClock;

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
    VideoEncoder encoder(job.container, frames[0].width, frames[0].height,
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

}  // namespace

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

const EncodedVideo& RenderedVideos::Find(const BuildContext& ctx, const std::string& condition,
                                         const std::string& token, Container container) const {
  const std::string key = ctx.VideoKey(condition, token);
  for (const auto& j : jobs)
    if (j.condition->name == condition && j.key == key && j.container == container) return *j.video;
  throw core::Error("internal: no video for " + condition + "/" + token);
}

namespace {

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

}  // namespace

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
    VideoEncoder encoder(k, b[0].width, b[0].height, Rational{static_cast<int>(ctx.fps()), 1},
                         VideoOptions{});
    for (int f = 0; f < n; ++f) encoder.Add(CrossfadeFrame(a, b, f, hold));
    const std::string name(ContainerName(k));
    const std::string file = "crossfade-natural-" + plf_name + "." + name;
    AudioInput input{clean.samples.data(), clean.samples.size(), clean.sample_rate, 0.0};
    WriteStimulus(ctx.root / file, encoder.Finish(), &input, AudioOptions{});
    ++out.files;
    out.crossfade[name] = {{"file", file},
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

}  // namespace plavis::stimuli
