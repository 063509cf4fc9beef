#pragma once
// Building a whole stimulus set from a design (docs/STIMULI.md): speech in noise at exact SNRs,
// the videos of every visual condition (each VCV's video rendered and encoded once, then muxed
// with the audio of each SNR), McGurk dubbings aligned on an acoustic landmark, the natural →
// plf cross-fade, a decode-back check of every file, and the manifest (TSV and JSON).

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/image.h"
#include "core/json.h"
#include "corpora/labels/textgrid.h"
#include "stimuli/audio/audio.h"
#include "stimuli/set/landmarks.h"
#include "stimuli/set/set_design.h"

namespace plavis::stimuli {

/// The recorded speech of one token: audio from 0 and its phone labels (tier "phones", SAMPA,
/// silences labelled ""), when there are labels.
struct TokenSpeech {
  Audio audio;
  corpora::TextGrid labels;
};

/// Where the set's material comes from: the embedded virtual speaker (corpora/speaker) or a
/// lab's recordings. Video() is called from several worker threads at once.
class RecordingSource {
 public:
  virtual ~RecordingSource() = default;
  virtual TokenSpeech Speech(const std::string& token) = 0;
  /// The token's video in a visual condition (natural or point-light), frame k showing the
  /// speech at time t0_s + k / fps (before the speech starts and after it ends: the silent
  /// posture). All frames have the same even size.
  virtual std::vector<core::Image> Video(const std::string& token, const ConditionSpec& condition,
                                         double t0_s, int frames, double fps) = 0;
  /// The size of the frames Video() returns (width, height), also that of the audio-only
  /// condition's still frame.
  virtual std::pair<int, int> FrameSize() const = 0;
  /// Called by each worker thread before it ends: per-thread resources (GL contexts) are
  /// released on their own thread.
  virtual void ReleaseThread() {}
  /// One line naming the source (the manifest's `source`).
  virtual std::string Describe() const = 0;
};

/// The build fails when the SNR of a file's decoded audio (manifest `delivered_snr_db`) is
/// further than this from its target.
inline constexpr double kMaxDeliveredSnrErrorDb = 0.1;

struct SetBuildOptions {
  int threads = 2;     ///< worker threads (rendering, encoding, muxing)
  bool quiet = false;  ///< no progress bar
  bool check = true;   ///< decode every file back (A/V offset, durations) for the manifest
  /// The set's pass/fail limits (manifest "checks"); the decode-back ones only with `check`.
  /// |achieved − target| SNR of every WAV's mixture, dB (the 16-bit mixtures measure within
  /// 1e-4 dB, docs/STIMULI-AUDIO.md).
  double max_snr_error_db = 0.05;
  /// |delivered − target| SNR of every decoded MP4/WebM audio, dB.
  double max_delivered_snr_error_db = kMaxDeliveredSnrErrorDb;
  /// |measured A/V offset| of every decoded file, ms (the offset is measured to the sample).
  double max_av_offset_ms = 2.0;
  /// |video − audio duration| of every decoded file, in video frames.
  double max_duration_mismatch_frames = 1.0;

  void Check() const;  ///< throws core::InputError naming the bad field
};

struct SetBuildSummary {
  bool checked = false;     ///< the files were decoded back (SetBuildOptions::check)
  int files = 0;            ///< A/V files of the manifest (MP4/WebM): its rows
  int crossfade_files = 0;  ///< the cross-fade's A/V files (one per container), not in the rows
  int wav_files = 0;
  int videos_encoded = 0;  ///< distinct videos rendered and encoded
  double seconds = 0;
  /// Thread time. mux and check: the manifest's files (check: decode-back, delivered SNR, hash,
  /// and the clean speech's delivery path, once per audio variant and container).
  double render_seconds = 0, encode_seconds = 0, mux_seconds = 0, check_seconds = 0;
  int frames_rendered = 0;
  /// Per style (natural, plf): frames rendered and the time spent rendering them (all threads).
  int natural_frames = 0, plf_frames = 0;
  double natural_seconds = 0, plf_seconds = 0;
  int encoded_frames = 0;       ///< frames through the video encoders (every container)
  double max_snr_error_db = 0;  ///< |achieved − target| over every file (the WAV's mixture)
  /// |delivered − target| over every checked file (the decoded MP4/WebM audio).
  double max_delivered_snr_error_db = 0;
  double max_av_offset_error_ms = 0;  ///< |measured − intended| over every checked file
  double max_duration_mismatch_frames = 0;
};

/// Builds the set into `out` (atomically: the folder appears complete or not at all), in six
/// phases: the tokens' speech and timelines; every (condition, video token, container) video
/// rendered and encoded once; every audio variant mixed once (WAV); every file muxed and
/// checked; the cross-fade and preview.png; manifest.{tsv,json} and design.json. Throws
/// core::InputError for bad options (naming the field) or material, core::Error when a file
/// fails one of the options' limits (naming the file or the worst value).
SetBuildSummary BuildStimulusSet(const StimulusDesign& design, RecordingSource& source,
                                 const std::filesystem::path& out, const SetBuildOptions& options);

/// The build's figures as `plavis stimuli build --json` prints them (docs/CLI.md): counts,
/// thread times (s) and the worst errors; max_delivered_snr_error_db null when not checked.
core::Json BuildSummaryJson(const SetBuildSummary& summary);

}  // namespace plavis::stimuli
