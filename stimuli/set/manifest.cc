#include "stimuli/set/manifest.h"

#include "core/atomic_output.h"

namespace plavis::stimuli {
namespace {

using Json = core::Json;

Json OptionalText(const std::optional<std::string>& text) {
  return text ? Json(*text) : Json(nullptr);
}

}  // namespace

Json ManifestRow::ToJson() const {
  Json j;
  j["file"] = file;
  j["id"] = id;
  j["condition"] = condition;
  j["container"] = ContainerName(container);
  j["audio_token"] = audio_token;
  j["video_token"] = video_token;
  j["vowel"] = vowel;
  j["audio_consonant"] = audio_consonant;
  j["video_consonant"] = video_consonant;
  j["mcgurk"] = mcgurk;
  j["snr_db"] = snr_db;
  j["achieved_snr_db"] = achieved_snr_db;
  j["quantised_snr_db"] = quantised_snr_db;
  j["delivered_snr_db"] = core::OptionalNumber(delivered_snr_db);
  j["delivered_speech_change_db"] = core::OptionalNumber(delivered_speech_change_db);
  j["delivered_noise_change_db"] = core::OptionalNumber(delivered_noise_change_db);
  j["speech_gain"] = speech_gain;
  j["noise_gain"] = noise_gain;
  j["peak_dbfs"] = peak_dbfs;
  j["noise_kind"] = NoiseKindName(noise_kind);
  j["noise_seed"] = noise_seed;
  j["level_policy"] = LevelPolicyName(level_policy);
  j["level_dbfs"] = level_dbfs;
  j["lead_in_s"] = lead_in_s;
  j["lead_out_s"] = lead_out_s;
  j["ramp_s"] = ramp_s;
  j["asynchrony_ms"] = asynchrony_ms;
  j["audio_shift_ms"] = audio_shift_ms;
  j["fps"] = fps;
  j["frames"] = frames;
  j["video_duration_s"] = core::OptionalNumber(video_duration_s);
  j["audio_duration_s"] = core::OptionalNumber(audio_duration_s);
  j["intended_av_offset_ms"] = intended_av_offset_ms;
  j["measured_av_offset_ms"] = core::OptionalNumber(measured_av_offset_ms);
  j["video_check"] = OptionalText(video_check);
  j["wav"] = wav;
  j["sha256"] = sha256;
  return j;
}

std::string ManifestTsv(const std::vector<ManifestRow>& rows) {
  std::string tsv;
  for (const ManifestRow& row : rows) {
    const Json j = row.ToJson();
    if (tsv.empty()) {
      for (const auto& [key, value] : j.items()) tsv += (tsv.empty() ? "" : "\t") + key;
      tsv += "\n";
    }
    std::string line;
    for (const auto& [key, value] : j.items()) {
      if (!line.empty()) line += '\t';
      line += value.is_string() ? value.get<std::string>() : value.is_null() ? "NA" : value.dump();
    }
    tsv += line + "\n";
  }
  return tsv;
}

Json ManifestJson(const SetManifest& manifest) {
  Json files = Json::array();
  for (const ManifestRow& row : manifest.rows) files.push_back(row.ToJson());
  const ManifestChecks& c = manifest.checks;
  Json j;
  j["format"] = "plavis-stimulus-set/1";
  j["design"] = manifest.design;
  j["source"] = manifest.source;
  j["frame_size"] = {manifest.frame_width, manifest.frame_height};
  j["files"] = files;
  j["crossfade"] = manifest.crossfade;
  j["preview"] = manifest.preview;
  j["checks"] = {
      {"max_snr_error_db", c.max_snr_error_db},
      {"max_delivered_snr_error_db", core::OptionalNumber(c.max_delivered_snr_error_db)},
      {"max_av_offset_error_ms", core::OptionalNumber(c.max_av_offset_error_ms)},
      {"max_duration_mismatch_frames", core::OptionalNumber(c.max_duration_mismatch_frames)}};
  return j;
}

void WriteManifest(const std::filesystem::path& dir, const SetManifest& manifest) {
  core::WriteFileAtomically(dir / "manifest.tsv", ManifestTsv(manifest.rows));
  core::WriteFileAtomically(dir / "manifest.json", ManifestJson(manifest).dump(2) + "\n");
}

}  // namespace plavis::stimuli
