#include "stimuli/set/builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "core/progress.h"
#include "core/text.h"
#include "stimuli/audio/activity.h"
#include "stimuli/audio/delivered_snr.h"
#include "stimuli/av/decode_back.h"
#include "stimuli/av/stimulus_writer.h"
#include "stimuli/set/build_phases.h"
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

// ---- Phase 4: every file, the condition's encoded video muxed with the variant's audio, then
//      checked.

struct FileRow {
  const PlannedStimulus* plan;
  Container container;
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
    for (Container k : ctx.design.containers) {
      const std::string name(ContainerName(k));
      const bool first =
          decoded_streams
              .insert(s.condition + "/" + ctx.VideoKey(s.condition, s.video_token) + "/" + name)
              .second;
      rows.push_back({&s,
                      k,
                      s.condition + "/" + s.id + "." + name,  // the names are the extensions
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
