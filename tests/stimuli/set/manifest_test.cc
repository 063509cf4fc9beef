// The stimulus set's manifest (stimuli/set/manifest.h): one row type written as JSON and TSV by
// one writer; the expected documents are written out by hand.
#include "stimuli/set/manifest.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

ManifestRow NilRow() {
  ManifestRow r;
  r.file = "nil/nil_aba_snr-06.mp4";
  r.id = "nil_aba_snr-06";
  r.condition = "nil";
  r.container = Container::kMp4;
  r.audio_token = r.video_token = "aba";
  r.vowel = "a";
  r.audio_consonant = r.video_consonant = "b";
  r.snr_db = -6;
  r.achieved_snr_db = -6.25;
  r.quantised_snr_db = -6.5;
  r.speech_gain = 0.5;
  r.noise_gain = 2;
  r.peak_dbfs = -3.5;
  r.noise_kind = NoiseKind::kWhite;
  r.noise_seed = 18446744073709551615ull;  // 2^64 − 1: written as an unsigned integer
  r.level_policy = LevelPolicy::kSpeechConstant;
  r.level_dbfs = -40;
  r.lead_in_s = r.lead_out_s = 0.1;
  r.ramp_s = 0.05;
  r.fps = 50;
  r.frames = 52;
  r.wav = "audio/aba_snr-06.wav";
  r.sha256 = "ab12";
  return r;
}

const char kHeader[] =
    "file\tid\tcondition\tcontainer\taudio_token\tvideo_token\tvowel\taudio_consonant\t"
    "video_consonant\tmcgurk\tsnr_db\tachieved_snr_db\tquantised_snr_db\tdelivered_snr_db\t"
    "delivered_speech_change_db\tdelivered_noise_change_db\tspeech_gain\tnoise_gain\tpeak_dbfs\t"
    "noise_kind\tnoise_seed\tlevel_policy\tlevel_dbfs\tlead_in_s\tlead_out_s\tramp_s\t"
    "asynchrony_ms\taudio_shift_ms\tfps\tframes\tvideo_duration_s\taudio_duration_s\t"
    "intended_av_offset_ms\tmeasured_av_offset_ms\tvideo_check\twav\tsha256\n";

TEST(Manifest, UncheckedRowHasNaWhereNothingWasDecoded) {
  EXPECT_EQ(ManifestTsv({NilRow()}),
            std::string(kHeader) +
                "nil/nil_aba_snr-06.mp4\tnil_aba_snr-06\tnil\tmp4\taba\taba\ta\tb\tb\tfalse\t-6.0\t"
                "-6.25\t-6.5\tNA\tNA\tNA\t0.5\t2.0\t-3.5\twhite\t18446744073709551615\tspeech\t"
                "-40.0\t0.1\t0.1\t0.05\t0.0\t0.0\t50.0\t52\tNA\tNA\t0.0\tNA\tNA\t"
                "audio/aba_snr-06.wav\tab12\n");
}

TEST(Manifest, CheckedRowHasTheMeasurements) {
  ManifestRow r = NilRow();
  r.mcgurk = true;
  r.delivered_snr_db = -6.125;
  r.delivered_speech_change_db = -0.25;
  r.delivered_noise_change_db = 0.5;
  r.asynchrony_ms = 170;
  r.audio_shift_ms = 5.5;
  r.video_duration_s = 1.04;
  r.audio_duration_s = 1.0625;
  r.measured_av_offset_ms = 0;
  r.video_check = "demuxed";
  const std::string tsv = ManifestTsv({r, NilRow()});
  std::istringstream lines(tsv);
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  EXPECT_EQ(header + "\n", kHeader);
  EXPECT_EQ(first + "\n",
            "nil/nil_aba_snr-06.mp4\tnil_aba_snr-06\tnil\tmp4\taba\taba\ta\tb\tb\ttrue\t-6.0\t"
            "-6.25\t-6.5\t-6.125\t-0.25\t0.5\t0.5\t2.0\t-3.5\twhite\t18446744073709551615\t"
            "speech\t-40.0\t0.1\t0.1\t0.05\t170.0\t5.5\t50.0\t52\t1.04\t1.0625\t0.0\t0.0\t"
            "demuxed\taudio/aba_snr-06.wav\tab12\n");
  // One header, then one line per row.
  EXPECT_EQ(std::count(tsv.begin(), tsv.end(), '\n'), 3);
  EXPECT_EQ(ManifestTsv({}), "");
}

TEST(Manifest, JsonDocument) {
  SetManifest m;
  m.design = {{"name", "x"}};
  m.source = "a source";
  m.frame_width = 384;
  m.frame_height = 576;
  m.checks.max_snr_error_db = 0.25;
  EXPECT_EQ(ManifestJson(m).dump(),
            R"({"format":"plavis-stimulus-set/1","design":{"name":"x"},"source":"a source",)"
            R"("frame_size":[384,576],"files":[],"crossfade":null,"preview":null,)"
            R"("checks":{"max_snr_error_db":0.25,"max_delivered_snr_error_db":null,)"
            R"("max_av_offset_error_ms":null,"max_duration_mismatch_frames":null}})");
  m.rows = {NilRow()};
  m.preview = "preview.png";
  m.checks.max_delivered_snr_error_db = 0.125;
  m.checks.max_av_offset_error_ms = 0;
  m.checks.max_duration_mismatch_frames = 0.5;
  const core::Json j = ManifestJson(m);
  EXPECT_EQ(j["files"].size(), 1u);
  EXPECT_EQ(j["files"][0]["noise_seed"].get<std::uint64_t>(), 18446744073709551615ull);
  EXPECT_TRUE(j["files"][0]["delivered_snr_db"].is_null());
  EXPECT_EQ(j["preview"], "preview.png");
  EXPECT_EQ(j["checks"].dump(),
            R"({"max_snr_error_db":0.25,"max_delivered_snr_error_db":0.125,)"
            R"("max_av_offset_error_ms":0.0,"max_duration_mismatch_frames":0.5})");
}

TEST(Manifest, WriterWritesBothFiles) {
  testing::TempDir dir;
  SetManifest m;
  m.rows = {NilRow()};
  WriteManifest(dir.path(), m);
  std::ifstream tsv(dir / "manifest.tsv"), json(dir / "manifest.json");
  std::stringstream t, j;
  t << tsv.rdbuf();
  j << json.rdbuf();
  EXPECT_EQ(t.str(), ManifestTsv(m.rows));
  EXPECT_EQ(j.str(), ManifestJson(m).dump(2) + "\n");
}

}  // namespace
}  // namespace plavis::stimuli
