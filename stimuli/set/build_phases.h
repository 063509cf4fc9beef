#pragma once
// The phases of BuildStimulusSet (builder.cc) and what they hand each other; internal to
// stimuli/set. The videos (phase 2, and the cross-fade, phase 5) are made in build_videos.cc,
// the audio variants (phase 3) in build_audio.cc.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/json.h"
#include "stimuli/audio/activity.h"
#include "stimuli/audio/mix.h"
#include "stimuli/av/stimulus_writer.h"
#include "stimuli/av/video_encoder.h"
#include "stimuli/set/builder.h"

namespace plavis::stimuli {

using BuildClock = std::chrono::steady_clock;

inline long long Nanoseconds(BuildClock::time_point a, BuildClock::time_point b) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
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

/// A stimulus's audio variant: its id without its condition prefix.
inline std::string AudioKey(const PlannedStimulus& s) {
  return s.id.substr(s.condition.size() + 1);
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

// ---- Phase 2 (build_videos.cc): each (condition, video token, container) rendered and
//      encoded once.

struct VideoJob {
  const ConditionSpec* condition;
  std::string key;    ///< BuildContext::VideoKey
  std::string token;  ///< a token of that key
  Container container;
  std::optional<EncodedVideo> video;
};

/// What the render phase leaves for the later ones.
struct RenderedVideos {
  std::vector<VideoJob> jobs;
  /// The natural and plf frames of the cross-fade's token, by condition kind ("natural") or
  /// point-light condition name.
  std::map<std::string, std::vector<core::Image>> crossfade_frames;
  int frame_width = 0, frame_height = 0;

  /// The encoded video of `token` in `condition` and `container` (core::Error if none).
  const EncodedVideo& Find(const BuildContext& ctx, const std::string& condition,
                           const std::string& token, Container container) const;
};

/// Renders and encodes every video of the plan (and the cross-fade token's) on the options'
/// worker threads; keeps the cross-fade's frames.
RenderedVideos RenderAndEncodeVideos(BuildContext& ctx, RecordingSource& source);

// ---- Phase 3 (build_audio.cc): one mixture per (audio token, video token, asynchrony, SNR),
//      shared by every visual condition, written as WAV.

struct AudioVariant {
  std::string key;  ///< file stem in audio/, shared by every visual condition
  const PlannedStimulus* plan = nullptr;
  Mix mix;
  double intended_shift_ms = 0;  ///< McGurk: where the audio token's speech was placed relative
                                 ///< to the video token's (landmark alignment + asynchrony)
  std::string wav;
  double ramp_s = 0;  ///< the fade actually applied
  /// By container: mix.speech_part sent through the file's audio path (DeliveredAudio), the
  /// reference of the delivered SNR; only when the files are checked.
  std::map<Container, Audio> delivered_speech;
};

struct AudioVariants {
  std::vector<AudioVariant> list;
  std::map<std::string, int> index_of_key;
};

/// Mixes every audio variant of the plan and writes its WAV, on the options' worker threads.
AudioVariants MixAudioVariants(BuildContext& ctx);

// ---- Phase 5 (build_videos.cc): the cross-fade natural → plf of one utterance.

/// What the cross-fade phase adds to the manifest.
struct CrossfadeOutput {
  core::Json crossfade = nullptr;  ///< by container
  core::Json preview = nullptr;
  int files = 0;
};

/// Encodes the cross-fade in every container and writes preview.png, when the design asks for
/// a cross-fade and a natural and a point-light condition rendered its token.
CrossfadeOutput WriteCrossfade(const BuildContext& ctx, const RenderedVideos& videos);

}  // namespace plavis::stimuli
