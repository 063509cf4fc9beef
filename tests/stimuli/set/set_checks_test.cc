// The stimulus set's pass/fail checks (stimuli/set/set_checks.h) on rows written by hand.
#include "stimuli/set/set_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// 0.04 s × 25 Hz in doubles.
constexpr double kFrameCount = 1e-12;

ManifestRow Row(const std::string& file, double snr, double achieved, double delivered,
                double offset_ms, double video_s, double audio_s, double fps) {
  ManifestRow r;
  r.file = file;
  r.snr_db = snr;
  r.achieved_snr_db = achieved;
  r.delivered_snr_db = delivered;
  r.measured_av_offset_ms = offset_ms;
  r.video_duration_s = video_s;
  r.audio_duration_s = audio_s;
  r.fps = fps;
  return r;
}

std::vector<ManifestRow> Rows() {
  return {Row("a.mp4", -6, -6.03125, -6.0625, 0.5, 1.04, 1.045, 50),
          Row("b.mp4", 6, 6.015625, 6.125, -1.5, 1.04, 1.0, 25),
          // No audio to correlate: a NaN offset leaves the maximum as it is.
          Row("c.mp4", 0, 0, -0.125, std::numeric_limits<double>::quiet_NaN(), 1, 1, 50)};
}

TEST(SetChecks, WorstCasesOverTheRows) {
  std::string worst;
  const ManifestChecks c = FindWorstCases(Rows(), true, &worst);
  EXPECT_DOUBLE_EQ(c.max_snr_error_db, 0.03125);
  EXPECT_DOUBLE_EQ(c.max_delivered_snr_error_db.value(), 0.125);
  EXPECT_EQ(worst, "c.mp4");  // b and c both 0.125 off: the last one
  EXPECT_DOUBLE_EQ(c.max_av_offset_error_ms.value(), 1.5);
  // b: 0.04 s × 25 Hz = 1 frame; a: 0.005 s × 50 Hz = 0.25 frame.
  EXPECT_NEAR(c.max_duration_mismatch_frames.value(), 1.0, kFrameCount);
  const ManifestChecks u = FindWorstCases(Rows(), false, nullptr);
  EXPECT_DOUBLE_EQ(u.max_snr_error_db, 0.03125);
  EXPECT_FALSE(u.max_delivered_snr_error_db || u.max_av_offset_error_ms ||
               u.max_duration_mismatch_frames);
}

TEST(SetChecks, LimitsAreInclusiveAndNameTheWorstFile) {
  ManifestChecks c;
  c.max_snr_error_db = 0.05;
  c.max_delivered_snr_error_db = 0.1;
  c.max_av_offset_error_ms = 2;
  c.max_duration_mismatch_frames = 1;
  const SetBuildOptions defaults;
  EXPECT_NO_THROW(EnforceLimits(c, "x.mp4", defaults));
  c.max_delivered_snr_error_db = 0.25;
  try {
    EnforceLimits(c, "plf/plf_aba_snr-06.mp4", defaults);
    ADD_FAILURE() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "plf/plf_aba_snr-06.mp4: the SNR of the decoded audio differs from the target by "
              "0.250000 dB (> 0.1 dB)");
  }
  // Not decoded back: only the WAV's limit applies.
  SetBuildOptions unchecked;
  unchecked.check = false;
  EXPECT_NO_THROW(EnforceLimits(c, "x.mp4", unchecked));
  c.max_snr_error_db = 0.0625;
  EXPECT_THROW(EnforceLimits(c, "x.mp4", unchecked), core::Error);
  // A wider limit set in the options.
  SetBuildOptions wide;
  wide.max_snr_error_db = 0.125;
  wide.max_delivered_snr_error_db = 0.5;
  c.max_duration_mismatch_frames = 1.5;
  try {
    EnforceLimits(c, "x.mp4", wide);
    ADD_FAILURE() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "a file's audio and video durations differ by 1.500000 frames (> 1)");
  }
}

TEST(SetChecks, OptionsAreCheckedNamingTheField) {
  EXPECT_NO_THROW(SetBuildOptions().Check());
  SetBuildOptions o;
  o.max_av_offset_ms = 0;
  try {
    o.Check();
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "SetBuildOptions::max_av_offset_ms: expected a positive finite limit, got 0");
  }
  o = {};
  o.max_snr_error_db = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(o.Check(), core::InputError);
  o = {};
  o.max_duration_mismatch_frames = -1;
  EXPECT_THROW(o.Check(), core::InputError);
  o = {};
  o.threads = 0;
  EXPECT_THROW(o.Check(), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
