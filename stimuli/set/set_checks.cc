#include "stimuli/set/set_checks.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"
#include "core/text.h"

namespace plavis::stimuli {
namespace {

[[noreturn]] void BadLimit(const char* field, double value) {
  throw core::InputError(std::string("SetBuildOptions::") + field +
                         ": expected a positive finite limit, got " + core::FormatNumber(value));
}

}  // namespace

void SetBuildOptions::Check() const {
  if (threads < 1)
    throw core::InputError("SetBuildOptions::threads: expected at least 1, got " +
                           std::to_string(threads));
  const std::pair<const char*, double> limits[] = {
      {"max_snr_error_db", max_snr_error_db},
      {"max_delivered_snr_error_db", max_delivered_snr_error_db},
      {"max_av_offset_ms", max_av_offset_ms},
      {"max_duration_mismatch_frames", max_duration_mismatch_frames}};
  for (const auto& [field, value] : limits)
    if (!std::isfinite(value) || value <= 0) BadLimit(field, value);
}

ManifestChecks FindWorstCases(const std::vector<ManifestRow>& rows, bool checked,
                              std::string* worst_delivered_file) {
  ManifestChecks c;
  double delivered = 0, offset = 0, mismatch = 0;
  for (const ManifestRow& row : rows) {
    c.max_snr_error_db = std::max(c.max_snr_error_db, std::abs(row.achieved_snr_db - row.snr_db));
    if (!checked) continue;
    const double delivered_err = std::abs(row.delivered_snr_db.value() - row.snr_db);
    if (delivered_err >= delivered) {
      delivered = delivered_err;
      if (worst_delivered_file) *worst_delivered_file = row.file;
    }
    // A NaN offset (no audio to correlate) leaves the maximum as it is.
    offset = std::max(offset, std::abs(row.measured_av_offset_ms.value()));
    mismatch = std::max(
        mismatch, std::abs(row.video_duration_s.value() - row.audio_duration_s.value()) * row.fps);
  }
  if (checked) {
    c.max_delivered_snr_error_db = delivered;
    c.max_av_offset_error_ms = offset;
    c.max_duration_mismatch_frames = mismatch;
  }
  return c;
}

void EnforceLimits(const ManifestChecks& c, const std::string& worst_delivered_file,
                   const SetBuildOptions& options) {
  if (c.max_snr_error_db > options.max_snr_error_db)
    throw core::Error("achieved SNR differs from the target by " +
                      std::to_string(c.max_snr_error_db) + " dB (> " +
                      core::FormatNumber(options.max_snr_error_db) + " dB)");
  if (!options.check) return;
  if (c.max_delivered_snr_error_db.value_or(0) > options.max_delivered_snr_error_db)
    throw core::Error(worst_delivered_file +
                      ": the SNR of the decoded audio differs from the target by " +
                      std::to_string(*c.max_delivered_snr_error_db) + " dB (> " +
                      core::FormatNumber(options.max_delivered_snr_error_db) + " dB)");
  if (c.max_av_offset_error_ms.value_or(0) > options.max_av_offset_ms)
    throw core::Error("a file's measured A/V offset is " +
                      std::to_string(*c.max_av_offset_error_ms) + " ms (> " +
                      core::FormatNumber(options.max_av_offset_ms) + " ms)");
  if (c.max_duration_mismatch_frames.value_or(0) > options.max_duration_mismatch_frames)
    throw core::Error("a file's audio and video durations differ by " +
                      std::to_string(*c.max_duration_mismatch_frames) + " frames (> " +
                      core::FormatNumber(options.max_duration_mismatch_frames) + ")");
}

}  // namespace plavis::stimuli
