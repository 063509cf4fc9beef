// Parts of the stimulus builder that need no recording source (stimuli/set/builder.h): the
// build summary's JSON as `plavis stimuli build --json` prints it, a fixed document.
#include "stimuli/set/builder.h"

#include <gtest/gtest.h>

namespace plavis::stimuli {
namespace {

SetBuildSummary Summary() {
  SetBuildSummary s;
  s.files = 18;
  s.crossfade_files = 1;
  s.wav_files = 6;
  s.videos_encoded = 5;
  s.seconds = 10.5;
  s.natural_frames = 52;
  s.natural_seconds = 4.25;
  s.plf_frames = 104;
  s.plf_seconds = 1.5;
  s.encoded_frames = 364;
  s.encode_seconds = 1.75;
  s.mux_seconds = 0.75;
  s.check_seconds = 0.5;
  s.max_snr_error_db = 1e-5;
  s.max_delivered_snr_error_db = 0.024;
  s.max_av_offset_error_ms = 0;
  return s;
}

TEST(BuildSummaryJson, CheckedBuild) {
  SetBuildSummary s = Summary();
  s.checked = true;
  EXPECT_EQ(BuildSummaryJson(s).dump(),
            R"({"files":18,"crossfade_files":1,"wav_files":6,"videos_encoded":5,"seconds":10.5,)"
            R"("natural_frames":52,"natural_render_s":4.25,"plf_frames":104,"plf_render_s":1.5,)"
            R"("encoded_frames":364,"encode_s":1.75,"mux_s":0.75,"check_s":0.5,)"
            R"("max_snr_error_db":1e-05,"max_delivered_snr_error_db":0.024,)"
            R"("max_av_offset_error_ms":0.0})");
}

TEST(BuildSummaryJson, UncheckedBuildHasNoDeliveredSnr) {
  const core::Json j = BuildSummaryJson(Summary());
  EXPECT_TRUE(j["max_delivered_snr_error_db"].is_null());
  EXPECT_EQ(j["max_av_offset_error_ms"].dump(), "0.0");
  EXPECT_EQ(j.size(), 16u);
}

}  // namespace
}  // namespace plavis::stimuli
