#pragma once
// The manifest of a stimulus set (docs/STIMULI.md, "Manifest"): one row per A/V file, the same
// columns in manifest.json ("files") and manifest.tsv, and the set's checks.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/json.h"
#include "stimuli/audio/level_policy.h"
#include "stimuli/audio/noise_kind.h"
#include "stimuli/av/container.h"

namespace plavis::stimuli {

/// One A/V file of the set: what it shows and plays, how its audio was mixed, and (when the
/// files are decoded back) what was measured of it. The optional fields are null (TSV "NA")
/// when the files were not decoded back.
struct ManifestRow {
  std::string file;  ///< relative to the set, e.g. "plf/plf_aba_snr-24.mp4"
  std::string id, condition;
  Container container = Container::kMp4;  ///< written as ContainerName
  std::string audio_token, video_token, vowel, audio_consonant, video_consonant;
  bool mcgurk = false;
  double snr_db = 0;            ///< the target
  double achieved_snr_db = 0;   ///< the WAV's mixture before quantisation (Mix)
  double quantised_snr_db = 0;  ///< the WAV's 16-bit samples
  /// The decoded MP4/WebM audio (MeasureDeliveredSnr).
  std::optional<double> delivered_snr_db, delivered_speech_change_db, delivered_noise_change_db;
  double speech_gain = 0, noise_gain = 0, peak_dbfs = 0;
  NoiseKind noise_kind = NoiseKind::kWhite;  ///< written as NoiseKindName
  std::uint64_t noise_seed = 0;
  LevelPolicy level_policy = LevelPolicy::kSpeechConstant;  ///< written as LevelPolicyName
  double level_dbfs = 0, lead_in_s = 0, lead_out_s = 0;
  double ramp_s = 0;  ///< the fade actually applied
  double asynchrony_ms = 0;
  double audio_shift_ms = 0;  ///< McGurk: where the audio token's speech was placed
  double fps = 0;             ///< the video's frame rate
  int frames = 0;             ///< video frames written
  std::optional<double> video_duration_s, audio_duration_s;  ///< decoded
  double intended_av_offset_ms = 0;
  std::optional<double> measured_av_offset_ms;  ///< decoded (DecodeReport::av_offset_s)
  std::optional<std::string> video_check;       ///< "decoded" or "demuxed"
  std::string wav;                              ///< the file's audio as WAV, relative to the set
  std::string sha256;

  /// The row as the manifest's JSON object: every field above in this order.
  core::Json ToJson() const;
};

/// The set's worst cases (manifest.json "checks"); the decode-back ones null when the files
/// were not decoded back.
struct ManifestChecks {
  double max_snr_error_db = 0;  ///< |achieved − target| over every file (the WAV's mixture)
  std::optional<double> max_delivered_snr_error_db;    ///< |delivered − target|
  std::optional<double> max_av_offset_error_ms;        ///< |measured − intended|
  std::optional<double> max_duration_mismatch_frames;  ///< |video − audio duration| × fps
};

/// Everything manifest.json holds.
struct SetManifest {
  core::Json design;   ///< DesignToJson
  std::string source;  ///< RecordingSource::Describe
  int frame_width = 0, frame_height = 0;
  std::vector<ManifestRow> rows;
  core::Json crossfade = nullptr;  ///< by container, or null without a cross-fade
  core::Json preview = nullptr;    ///< "preview.png", or null
  ManifestChecks checks;
};

/// The manifest's TSV: a header of the rows' JSON keys, then one line per row (strings as they
/// are, nulls as "NA", numbers and booleans as JSON writes them). Empty without rows.
std::string ManifestTsv(const std::vector<ManifestRow>& rows);
/// manifest.json's document ("format": "plavis-stimulus-set/1").
core::Json ManifestJson(const SetManifest& manifest);
/// Writes `dir`/manifest.tsv and `dir`/manifest.json, each atomically.
void WriteManifest(const std::filesystem::path& dir, const SetManifest& manifest);

}  // namespace plavis::stimuli
