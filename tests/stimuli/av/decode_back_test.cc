// Tests of DecodeBack and of the audio-video timing of written stimuli, measured two ways:
// by DecodeBack's cross-correlation, and independently by the ffmpeg/ffprobe tools on a file
// whose frame k is white and whose audio has a 1 ms click at k / fps.

#include "stimuli/av/decode_back.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "core/error.h"
#include "core/random.h"
#include "tests/stimuli/av/av_test_util.h"
#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

using testing::Encode;
using testing::FlashFrames;

constexpr double kOffsetTolerance_s = 0.002;  // docs/STIMULI.md's limit, ±2 ms
constexpr int kFrames = 60;                   // 1.2 s at 50 frames/s
constexpr Rational kFps{50, 1};
constexpr int kWhiteFrame = 30;  // shown at 30 / 50 = 0.6 s
// Start and duration are whole numbers of 1/50 s ticks converted to seconds in double: exact up
// to double rounding.
constexpr double kTimestampRounding_s = 1e-9;

// Speech-like test signal: seeded white noise under three syllable-like envelopes, 0.9 s long,
// so that the cross-correlation has a single sharp peak.
std::vector<float> Syllables(int rate) {
  core::Rng rng(core::kDefaultSeed);
  std::vector<float> samples(static_cast<std::size_t>(0.9 * rate));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double envelope = std::pow(std::sin(M_PI * t / 0.3), 2);
    samples[i] = static_cast<float>(0.2 * envelope * core::Gaussian(rng));
  }
  return samples;
}

// A 1 ms burst (three periods of 3 kHz) starting at `at_s`, silence elsewhere.
std::vector<float> Click(int rate, double length_s, double at_s) {
  std::vector<float> samples(static_cast<std::size_t>(std::lround(length_s * rate)), 0.0f);
  const std::size_t start = static_cast<std::size_t>(std::lround(at_s * rate));
  const std::size_t length = static_cast<std::size_t>(std::lround(0.001 * rate));
  for (std::size_t i = 0; i < length; ++i) {
    samples[start + i] = static_cast<float>(0.8 * std::sin(2 * M_PI * 3000.0 * i / rate));
  }
  return samples;
}

// Start of the 1 ms window of largest energy.
std::size_t ClickStart(const std::vector<float>& samples, int rate) {
  const std::size_t window = static_cast<std::size_t>(std::lround(0.001 * rate));
  double energy = 0, best = -1;
  std::size_t best_start = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    energy += static_cast<double>(samples[i]) * samples[i];
    if (i >= window) energy -= static_cast<double>(samples[i - window]) * samples[i - window];
    if (i + 1 >= window && energy > best) {
      best = energy;
      best_start = i + 1 - window;
    }
  }
  return best_start;
}

class AvTiming : public ::testing::TestWithParam<std::tuple<Container, double>> {
 protected:
  Container container() const { return std::get<0>(GetParam()); }
  double start_s() const { return std::get<1>(GetParam()); }
  std::string Name() const { return "stimulus." + std::string(ContainerName(container())); }
};

// DecodeBack's measurement: offset within 2 ms of start_s, exact frame count and rate,
// audio and video durations within one frame (0.02 s). The reference is at 22050 Hz (espeak-ng's
// rate), so the path 22050 -> 48 kHz (encoder) -> 22050 (measurement) is exercised.
TEST_P(AvTiming, DecodeBackMeasuresTheIntendedOffset) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(container(), FlashFrames(64, 48, kFrames, -1), kFps);
  const std::vector<float> speech = Syllables(22050);
  const AudioInput audio{speech.data(), speech.size(), 22050, start_s()};
  const auto path = dir / Name();
  WriteStimulus(path, video, &audio);
  const DecodeReport report = DecodeBack(path, &audio);
  EXPECT_EQ(report.video_codec, container() == Container::kMp4 ? "h264" : "vp9");
  EXPECT_EQ(report.audio_codec, container() == Container::kMp4 ? "aac" : "opus");
  EXPECT_EQ(report.pixel_format, "yuv420p");
  EXPECT_EQ(report.video_frames, kFrames);
  EXPECT_DOUBLE_EQ(report.fps, 50.0);
  EXPECT_TRUE(report.constant_frame_rate);
  EXPECT_NEAR(report.video_start_s, 0.0, kTimestampRounding_s);
  EXPECT_NEAR(report.video_duration_s, 1.2, kTimestampRounding_s);
  EXPECT_NEAR(report.audio_duration_s, report.video_duration_s, 1.0 / 50);
  EXPECT_NEAR(report.av_offset_s, start_s(), kOffsetTolerance_s);
  // White noise correlates with itself shifted by half a sample as sinc(1/2) = 2/pi = 0.64:
  // the lowest peak when start_s is not a whole number of reference samples (-0.03 s is
  // -661.5 samples at 22050 Hz).
  EXPECT_GT(report.av_offset_correlation, 0.6);
  RecordProperty("av_offset_error_ms", std::to_string(1000 * (report.av_offset_s - start_s())));
}

// Independent of DecodeBack: ffmpeg decodes the file; the click must be heard start_s after the
// white frame is shown, within 2 ms.
TEST_P(AvTiming, ClickIsHeardWithTheWhiteFrame) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(container(), FlashFrames(64, 48, kFrames, kWhiteFrame), kFps);
  const double white_s = kWhiteFrame / kFps.ToDouble();
  const std::vector<float> click = Click(48000, 1.0, white_s);
  const AudioInput audio{click.data(), click.size(), 48000, start_s()};
  const auto path = dir / Name();
  WriteStimulus(path, video, &audio);

  const std::vector<double> luma = testing::DecodeLumaMeans(path, 64, 48);
  const std::vector<double> frame_times = testing::ProbeFrameTimes(path, "v:0");
  ASSERT_EQ(luma.size(), static_cast<std::size_t>(kFrames));
  ASSERT_EQ(frame_times.size(), luma.size());
  const std::size_t white =
      static_cast<std::size_t>(std::max_element(luma.begin(), luma.end()) - luma.begin());
  EXPECT_EQ(white, static_cast<std::size_t>(kWhiteFrame));
  EXPECT_GT(luma[white], 230);  // full-range gray of white

  const std::vector<double> audio_times = testing::ProbeFrameTimes(path, "a:0");
  ASSERT_FALSE(audio_times.empty());
  const std::vector<float> heard = testing::DecodeAudio(path, 48000);
  const double click_s = audio_times.front() + ClickStart(heard, 48000) / 48000.0;
  EXPECT_NEAR(click_s - frame_times[white], start_s(), kOffsetTolerance_s)
      << "click at " << click_s << " s, white frame at " << frame_times[white] << " s";
  RecordProperty("click_error_ms",
                 std::to_string(1000 * (click_s - frame_times[white] - start_s())));
}

INSTANTIATE_TEST_SUITE_P(BothContainers, AvTiming,
                         ::testing::Combine(::testing::Values(Container::kMp4, Container::kWebm),
                                            ::testing::Values(0.0, 0.040, -0.030)),
                         [](const ::testing::TestParamInfo<AvTiming::ParamType>& info) {
                           const double s = std::get<1>(info.param);
                           return std::string(ContainerName(std::get<0>(info.param))) +
                                  (s == 0  ? "_together"
                                   : s > 0 ? "_audio_40ms_late"
                                           : "_audio_30ms_early");
                         });

TEST(DecodeBack, SameFileDecodesToTheSameFrames) {
  const plavis::testing::TempDir dir;
  for (Container container : {Container::kMp4, Container::kWebm}) {
    std::vector<core::Image> frames = FlashFrames(64, 48, 12, 4);
    for (int i = 0; i < 12; ++i) frames[i].at(3 * i, 20) = {255, 0, 0};
    const auto path = dir / ("f." + std::string(ContainerName(container)));
    WriteStimulus(path, Encode(container, frames, {25, 1}), nullptr);
    const DecodeReport first = DecodeBack(path, nullptr, true);
    const DecodeReport second = DecodeBack(path, nullptr, true);
    ASSERT_EQ(first.frames.size(), 12u);
    ASSERT_EQ(second.frames.size(), 12u);
    for (std::size_t i = 0; i < first.frames.size(); ++i) {
      EXPECT_TRUE(std::equal(first.frames[i].pixels.begin(), first.frames[i].pixels.end(),
                             second.frames[i].pixels.begin(),
                             [](const core::Rgb& a, const core::Rgb& b) {
                               return a.r == b.r && a.g == b.g && a.b == b.b;
                             }))
          << "frame " << i;
    }
    EXPECT_GT(first.frames[4].at(40, 40).r, 250);
    EXPECT_LT(first.frames[3].at(40, 40).r, 5);
  }
}

TEST(DecodeBack, DemuxedVideoGivesTheSameTimingAsDecoded) {
  // 60 frames at 50 fps with a 1.2 s audio: the packets alone must give what decoding gives
  // (the frame count and times are the container's; 60 frames = 1.2 s exactly).
  const plavis::testing::TempDir dir;
  const std::vector<float> audio = Syllables(22050);
  for (Container container : {Container::kMp4, Container::kWebm}) {
    const auto path = dir / ("d." + std::string(ContainerName(container)));
    const AudioInput input{audio.data(), audio.size(), 22050, 0.1};
    WriteStimulus(path, Encode(container, FlashFrames(64, 48, kFrames, kWhiteFrame), kFps), &input);
    const DecodeReport decoded = DecodeBack(path, &input, false, true);
    const DecodeReport demuxed = DecodeBack(path, &input, false, false);
    EXPECT_EQ(demuxed.video_frames, kFrames);
    EXPECT_EQ(demuxed.video_frames, decoded.video_frames);
    EXPECT_DOUBLE_EQ(demuxed.video_start_s, decoded.video_start_s);
    EXPECT_NEAR(demuxed.video_duration_s, 1.2, kTimestampRounding_s);
    EXPECT_DOUBLE_EQ(demuxed.video_duration_s, decoded.video_duration_s);
    EXPECT_TRUE(demuxed.constant_frame_rate);
    EXPECT_EQ(demuxed.pixel_format, "yuv420p");
    EXPECT_NEAR(demuxed.av_offset_s, 0.1, kOffsetTolerance_s);
    EXPECT_DOUBLE_EQ(demuxed.av_offset_s, decoded.av_offset_s);
  }
  EXPECT_THROW(DecodeBack(dir / "d.mp4", nullptr, true, false), core::InputError);
}

TEST(DecodeBack, NonMediaFileIsAnInputError) {
  const plavis::testing::TempDir dir;
  plavis::testing::WriteText(dir / "notes.mp4", "not a video");
  try {
    DecodeBack(dir / "notes.mp4", nullptr);
    FAIL() << "a text file was decoded";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "notes.mp4").string() + ": cannot", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(DecodeBack(dir / "missing.webm", nullptr), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
