// Tests of WriteStimulus: the container layouts read by other tools (ffprobe) and by hand
// (MP4 boxes, the WebM EBML header), atomic writing, input checks and the content hash.

#include "stimuli/av/stimulus_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/atomic_output.h"
#include "core/error.h"
#include "stimuli/av/decode_back.h"
#include "tests/stimuli/av/av_test_util.h"
#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

// ffprobe prints frame times with six decimals (rounding error up to 5e-7 s).
constexpr double kFfprobeResolution_s = 1e-6;

using testing::Encode;
using testing::FlashFrames;
using testing::Probe;

std::vector<float> Tone(int rate, double seconds, double hz) {
  std::vector<float> samples(static_cast<std::size_t>(std::lround(rate * seconds)));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i] = static_cast<float>(0.5 * std::sin(2 * M_PI * hz * i / rate));
  }
  return samples;
}

std::string FileBytes(const std::filesystem::path& path) { return core::ReadFile(path); }

// H.264 High yuv420p + AAC in an MP4 whose top-level boxes are ftyp, moov, ..., mdat (faststart:
// the moov index comes before the media data, read box by box from the file's bytes).
TEST(WriteStimulus, Mp4IsH264AacWithTheMoovBoxBeforeMdat) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(Container::kMp4, FlashFrames(64, 48, 30, 5), {25, 1});
  const std::vector<float> tone = Tone(22050, 1.0, 440);
  const AudioInput audio{tone.data(), tone.size(), 22050};
  const auto path = dir / "stimulus.mp4";
  WriteStimulus(path, video, &audio);
  const std::vector<std::string> boxes = testing::TopLevelBoxes(path);
  ASSERT_GE(boxes.size(), 3u);
  EXPECT_EQ(boxes[0], "ftyp");
  const auto moov = std::find(boxes.begin(), boxes.end(), "moov");
  const auto mdat = std::find(boxes.begin(), boxes.end(), "mdat");
  ASSERT_NE(moov, boxes.end());
  ASSERT_NE(mdat, boxes.end());
  EXPECT_LT(moov - boxes.begin(), mdat - boxes.begin());

  EXPECT_EQ(Probe(path, "v:0", "stream=codec_name"), "h264");
  EXPECT_EQ(Probe(path, "v:0", "stream=pix_fmt"), "yuv420p");
  EXPECT_EQ(Probe(path, "v:0", "stream=width"), "64");
  EXPECT_EQ(Probe(path, "v:0", "stream=height"), "48");
  EXPECT_EQ(Probe(path, "v:0", "stream=r_frame_rate"), "25/1");
  EXPECT_EQ(Probe(path, "v:0", "stream=nb_frames"), "30");
  EXPECT_EQ(Probe(path, "a:0", "stream=codec_name"), "aac");
  EXPECT_EQ(Probe(path, "a:0", "stream=sample_rate"), "48000");
  EXPECT_EQ(Probe(path, "a:0", "stream=channels"), "1");
  // The AAC encoder's 1024 priming samples: the first packet starts 1024 samples early, and the
  // edit list makes the first decoded sample start at 0.
  EXPECT_EQ(Probe(path, "a:0", "packet=pts -read_intervals %+#1"), "-1024");
  EXPECT_EQ(Probe(path, "a:0", "frame=pts -read_intervals %+#2"), "0");  // packet 1: all skipped
  // The track timescale (the stream's time base) is a multiple of 25: 25 · 2^9 = 12800.
  EXPECT_EQ(Probe(path, "v:0", "stream=time_base"), "1/12800");
  // Every frame at k / 25 s exactly.
  const std::vector<double> times = testing::ProbeFrameTimes(path, "v:0");
  ASSERT_EQ(times.size(), 30u);
  for (std::size_t k = 0; k < times.size(); ++k)
    EXPECT_NEAR(times[k], k / 25.0, kFfprobeResolution_s);
}

// 30000/1001 frames/s: the track timescale is 30000 (>= 10000, so not doubled) and frame k is at
// k · 1001 / 30000 s exactly.
TEST(WriteStimulus, Mp4KeepsAFractionalFrameRateExact) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(Container::kMp4, FlashFrames(64, 48, 12, -1), {30000, 1001});
  const auto path = dir / "ntsc.mp4";
  WriteStimulus(path, video, nullptr);
  EXPECT_EQ(Probe(path, "v:0", "stream=time_base"), "1/30000");
  EXPECT_EQ(Probe(path, "v:0", "stream=r_frame_rate"), "30000/1001");
  const std::vector<double> times = testing::ProbeFrameTimes(path, "v:0");
  ASSERT_EQ(times.size(), 12u);
  for (std::size_t k = 0; k < times.size(); ++k)
    EXPECT_NEAR(times[k], k * 1001 / 30000.0, kFfprobeResolution_s);
}

// VP9 yuv420p + Opus in a WebM: EBML magic 1A 45 DF A3 and the DocType element (ID 42 82,
// size 0x84) "webm", read from the bytes.
TEST(WriteStimulus, WebmIsVp9OpusWithTheWebmDocType) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(Container::kWebm, FlashFrames(64, 48, 50, 5), {50, 1});
  const std::vector<float> tone = Tone(48000, 0.9, 440);
  const AudioInput audio{tone.data(), tone.size(), 48000};
  const auto path = dir / "stimulus.webm";
  WriteStimulus(path, video, &audio);
  const std::string bytes = FileBytes(path);
  ASSERT_GE(bytes.size(), 64u);
  EXPECT_EQ(bytes.substr(0, 4), std::string("\x1a\x45\xdf\xa3"));
  EXPECT_NE(bytes.substr(0, 64).find(std::string("\x42\x82\x84webm")), std::string::npos);
  EXPECT_EQ(Probe(path, "v:0", "stream=codec_name"), "vp9");
  EXPECT_EQ(Probe(path, "v:0", "stream=pix_fmt"), "yuv420p");
  EXPECT_EQ(Probe(path, "v:0", "stream=r_frame_rate"), "50/1");
  EXPECT_EQ(Probe(path, "a:0", "stream=codec_name"), "opus");
  EXPECT_EQ(Probe(path, "a:0", "stream=sample_rate"), "48000");
  // CodecDelay (ID 56 AA, size 0x83) = libopus's 312-sample pre-skip at 48 kHz = 6 500 000 ns
  // = 0x632EA0; the demuxer puts the first block 6.5 ms (rounded to -7 ms) before 0 and the
  // decoder's first sample at 0.
  EXPECT_NE(bytes.find(std::string("\x56\xaa\x83\x63\x2e\xa0", 6)), std::string::npos);
  EXPECT_EQ(Probe(path, "a:0", "packet=pts -read_intervals %+#1"), "-7");
  EXPECT_EQ(Probe(path, "a:0", "frame=pts -read_intervals %+#1"), "0");
  const std::vector<double> times = testing::ProbeFrameTimes(path, "v:0");
  ASSERT_EQ(times.size(), 50u);
  for (std::size_t k = 0; k < times.size(); ++k)
    EXPECT_NEAR(times[k], k / 50.0, kFfprobeResolution_s);
}

TEST(WriteStimulus, VideoOnlyFileHasNoAudioStream) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(Container::kMp4, FlashFrames(64, 48, 10, -1), {50, 1});
  const auto path = dir / "silent.mp4";
  WriteStimulus(path, video, nullptr);
  EXPECT_EQ(Probe(path, "a", "stream=codec_name"), "");
  const DecodeReport report = DecodeBack(path, nullptr);
  EXPECT_EQ(report.audio_codec, "");
  EXPECT_EQ(report.video_frames, 10);
  EXPECT_TRUE(std::isnan(report.av_offset_s));
}

// An audio that ends more than one frame after the video is refused, naming the file; the
// previous file stays as it was and no temporary file is left behind.
TEST(WriteStimulus, FailureLeavesTheDestinationUntouched) {
  const plavis::testing::TempDir dir;
  const auto path = dir / "stimulus.mp4";
  plavis::testing::WriteText(path, "previous content");
  const EncodedVideo video = Encode(Container::kMp4, FlashFrames(64, 48, 25, -1), {25, 1});
  // Video 1 s; audio 1 s starting 0.05 s late ends 0.05 s (> 1 frame of 0.04 s) after it.
  const std::vector<float> tone = Tone(48000, 1.0, 440);
  const AudioInput audio{tone.data(), tone.size(), 48000, 0.05};
  try {
    WriteStimulus(path, video, &audio);
    FAIL() << "an audio longer than the video was accepted";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ": the audio ends at 1.05", 0), 0u)
        << e.what();
  }
  EXPECT_EQ(FileBytes(path), "previous content");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1);
  // 0.03 s late (< one frame over) is accepted.
  const AudioInput late{tone.data(), tone.size(), 48000, 0.03};
  WriteStimulus(path, video, &late);
  EXPECT_EQ(Probe(path, "a:0", "stream=codec_name"), "aac");
}

TEST(WriteStimulus, RejectsBadAudio) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(Container::kWebm, FlashFrames(64, 48, 10, -1), {25, 1});
  std::vector<float> samples(100, 0.0f);
  AudioInput audio{samples.data(), samples.size(), 0};
  EXPECT_THROW(WriteStimulus(dir / "a.webm", video, &audio), core::InputError);
  audio.sample_rate = 48000;
  samples[7] = std::nanf("");
  try {
    WriteStimulus(dir / "a.webm", video, &audio);
    FAIL() << "a NaN sample was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("audio sample 7: expected a finite value"),
              std::string::npos);
  }
  samples[7] = 0;
  audio.start_s = 0.5;  // the video lasts 0.4 s
  EXPECT_THROW(WriteStimulus(dir / "a.webm", video, &audio), core::InputError);
  audio.start_s = 0;
  AudioOptions options;
  options.sample_rate = 44100;
  try {
    WriteStimulus(dir / "a.webm", video, &audio, options);
    FAIL() << "Opus at 44100 Hz was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("WebM (Opus) expects 48000 Hz, got 44100"),
              std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "a.webm"));
}

// The same inputs give the same bytes (bit-exact muxing, no dates or version strings), hence
// the same content hash; Sha256Hex agrees with coreutils' sha256sum.
TEST(WriteStimulus, SameInputsGiveTheSameBytes) {
  const plavis::testing::TempDir dir;
  const std::vector<float> tone = Tone(22050, 0.5, 300);
  const AudioInput audio{tone.data(), tone.size(), 22050, 0.02};
  for (Container container : {Container::kMp4, Container::kWebm}) {
    SCOPED_TRACE(std::string(ContainerName(container)));
    const std::string ext = "." + std::string(ContainerName(container));
    const EncodedVideo video = Encode(container, FlashFrames(64, 48, 30, 3), {50, 1});
    WriteStimulus(dir / ("one" + ext), video, &audio);
    WriteStimulus(dir / ("two" + ext), video, &audio);
    const std::string hash = Sha256Hex(dir / ("one" + ext));
    EXPECT_EQ(hash, Sha256Hex(dir / ("two" + ext)));
    const std::string sum = testing::Run("sha256sum '" + (dir / ("one" + ext)).string() + "'");
    EXPECT_EQ(hash, sum.substr(0, 64));
  }
}

// FIPS 180-2 appendix B.1: SHA-256("abc").
TEST(Sha256Hex, KnownVector) {
  const plavis::testing::TempDir dir;
  plavis::testing::WriteText(dir / "abc.txt", "abc");
  EXPECT_EQ(Sha256Hex(dir / "abc.txt"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_THROW(Sha256Hex(dir / "missing"), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
