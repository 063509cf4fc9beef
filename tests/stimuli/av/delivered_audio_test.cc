// Tests of DeliveredAudio (an audio track through the file's path, decoded in memory) and of
// the audio path's fidelity: it gives what a player decodes from the written file (DecodeBack
// and, independently, the ffmpeg command-line tool), and white noise at 22 050 Hz keeps its
// power at 48 kHz, which the SNR of a stimulus needs.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "stimuli/av/decode_back.h"
#include "stimuli/av/stimulus_writer.h"
#include "tests/stimuli/av/av_test_util.h"
#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

// The noise's power change this test allows: the former defaults lost 0.28 dB, the current
// path about 0.03 dB (docs/STIMULI.md, "Delivered SNR"); 0.05 dB tells the two apart.
constexpr double kNoisePowerToleranceDb = 0.05;

using testing::Encode;
using testing::FlashFrames;

constexpr int kFrames = 60;  // 1.2 s at 50 frames/s: 26 460 samples at 22 050 Hz, 57 600 at 48 kHz
constexpr Rational kFps{50, 1};
constexpr std::size_t kDelivered = 57600;

// Seeded Gaussian white noise at 22 050 Hz, RMS 0.1 (−20 dBFS), as long as the video.
std::vector<float> Noise() {
  core::Rng rng(core::kDefaultSeed);
  std::vector<float> samples(26460);
  for (float& x : samples) x = static_cast<float>(0.1 * core::Gaussian(rng));
  return samples;
}

double PowerDb(const std::vector<float>& x, std::size_t n) {
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += double(x[i]) * x[i];
  return 10 * std::log10(sum / double(n));
}

class DeliveredAudioTest : public ::testing::TestWithParam<Container> {};

TEST_P(DeliveredAudioTest, IsWhatThePlayerDecodesFromTheFile) {
  const plavis::testing::TempDir dir;
  const EncodedVideo video = Encode(GetParam(), FlashFrames(64, 48, kFrames, -1), kFps);
  const std::vector<float> noise = Noise();
  const AudioInput audio{noise.data(), noise.size(), 22050};
  const auto path = dir / (std::string("noise.") + std::string(ContainerName(GetParam())));
  WriteStimulus(path, video, &audio);
  DecodeOptions options;
  options.keep_audio = true;
  const DecodeReport report = DecodeBack(path, nullptr, options);
  const std::vector<float> delivered = DeliveredAudio(TrackTiming::Of(video), audio);
  const std::vector<float> ffmpeg = testing::DecodeAudio(path, 48000);
  ASSERT_EQ(report.audio_sample_rate, 48000);
  ASSERT_GE(delivered.size(), kDelivered);
  ASSERT_GE(report.audio.size(), kDelivered);
  ASSERT_GE(ffmpeg.size(), kDelivered);
  double worst_decode_back = 0, worst_ffmpeg = 0;
  for (std::size_t i = 0; i < kDelivered; ++i) {
    worst_decode_back =
        std::max(worst_decode_back, double(std::abs(delivered[i] - report.audio[i])));
    worst_ffmpeg = std::max(worst_ffmpeg, double(std::abs(delivered[i] - ffmpeg[i])));
  }
  // The same decoder on the same packets, both from time 0: the same samples.
  EXPECT_EQ(worst_decode_back, 0.0);
  EXPECT_LT(worst_ffmpeg, 1e-6);
}

TEST_P(DeliveredAudioTest, WhiteNoiseKeepsItsPower) {
  // White noise fills the band up to 11 025 Hz evenly: a resampler whose passband ends below
  // that, or a coder that quantises coefficients away, lowers its power and so raises the SNR
  // a listener gets. Within 0.05 dB over the 1.2 s.
  const std::vector<float> noise = Noise();
  const AudioInput audio{noise.data(), noise.size(), 22050};
  const std::vector<float> delivered =
      DeliveredAudio(TrackTiming{GetParam(), kFps, kFrames}, audio);
  ASSERT_GE(delivered.size(), kDelivered);
  EXPECT_NEAR(PowerDb(delivered, kDelivered), PowerDb(noise, noise.size()), kNoisePowerToleranceDb);
}

INSTANTIATE_TEST_SUITE_P(Containers, DeliveredAudioTest,
                         ::testing::Values(Container::kMp4, Container::kWebm),
                         [](const auto& info) { return std::string(ContainerName(info.param)); });

TEST(DeliveredAudio, TheFormerDefaultsLostNoisePower) {
  // libswresample's own filter and AAC at 128 kbit/s (twoloop), the defaults before the build
  // checked the delivered SNR (docs/STIMULI.md): the noise comes out more than 0.2 dB weaker (0.15
  // dB in the resampler, the rest in AAC), i.e. every MP4 was louder in SNR than its label.
  const std::vector<float> noise = Noise();
  const AudioInput audio{noise.data(), noise.size(), 22050};
  AudioOptions former;
  former.resampler = Resampler::kSwr;
  former.swr_filter_size = 32;
  former.aac_bitrate = 128000;
  former.aac_coder = "twoloop";
  const std::vector<float> delivered =
      DeliveredAudio(TrackTiming{Container::kMp4, kFps, kFrames}, audio, former);
  ASSERT_GE(delivered.size(), kDelivered);
  EXPECT_LT(PowerDb(delivered, kDelivered) - PowerDb(noise, noise.size()), -0.2);
}

TEST(DeliveredAudio, BadResamplerOptionsNameTheField) {
  const std::vector<float> noise = Noise();
  const AudioInput audio{noise.data(), noise.size(), 22050};
  const TrackTiming timing{Container::kMp4, kFps, kFrames};
  AudioOptions options;
  options.soxr_cutoff = 0.999;
  try {
    DeliveredAudio(timing, audio, options);
    ADD_FAILURE() << "soxr_cutoff 0.999 accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("soxr_cutoff"), std::string::npos) << e.what();
  }
  options = {};
  options.soxr_precision = 40;
  EXPECT_THROW(DeliveredAudio(timing, audio, options), core::InputError);
  options = {};
  options.swr_filter_size = 2048;
  EXPECT_THROW(DeliveredAudio(timing, audio, options), core::InputError);
  options = {};
  options.aac_coder = "anmr";
  EXPECT_THROW(DeliveredAudio(timing, audio, options), core::InputError);
  EXPECT_THROW(DeliveredAudio(TrackTiming{Container::kMp4, kFps, 0}, audio), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
