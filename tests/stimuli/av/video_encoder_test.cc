// Tests of VideoEncoder: input checks, exact constant-rate timestamps, determinism, colours.

#include "stimuli/av/video_encoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/error.h"
#include "stimuli/av/decode_back.h"
#include "tests/stimuli/av/av_test_util.h"
#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

// A flat colour through BT.601 limited range, 8-bit rounding and lossy coding at crf 20 (H.264)
// or 32 (VP9): within 6 levels per channel.
constexpr int kFlatColourTolerance = 6;

using testing::Encode;
using testing::FlashFrames;

// Frames with detail that changes from frame to frame, so that the encoders do real work.
std::vector<core::Image> MovingSquare(int width, int height, int count) {
  std::vector<core::Image> frames;
  for (int i = 0; i < count; ++i) {
    core::Image image(width, height);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        image.at(x, y) = core::Rgb{static_cast<std::uint8_t>((x * 255) / width),
                                   static_cast<std::uint8_t>((y * 255) / height),
                                   static_cast<std::uint8_t>((x + y + 7 * i) % 256)};
      }
    }
    for (int y = 10; y < 30; ++y) {
      for (int x = 2 * i; x < 2 * i + 20 && x < width; ++x) image.at(x, y) = {255, 255, 255};
    }
    frames.push_back(std::move(image));
  }
  return frames;
}

TEST(VideoEncoder, RejectsOddSizes) {
  for (const auto& [w, h] : {std::pair{127, 96}, std::pair{128, 95}, std::pair{0, 96}}) {
    try {
      VideoEncoder encoder(Container::kMp4, w, h, {50, 1});
      FAIL() << w << "x" << h << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("expected positive even width and height"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(VideoEncoder, RejectsBadFrameRateAndOptions) {
  EXPECT_THROW(VideoEncoder(Container::kMp4, 64, 64, {0, 1}), core::InputError);
  EXPECT_THROW(VideoEncoder(Container::kWebm, 64, 64, {25, -1}), core::InputError);
  VideoOptions options;
  options.crf = 64;
  EXPECT_THROW(VideoEncoder(Container::kMp4, 64, 64, {25, 1}, options), core::InputError);
  options = {};
  options.vp9_cpu_used = 9;
  EXPECT_THROW(VideoEncoder(Container::kWebm, 64, 64, {25, 1}, options), core::InputError);
  options = {};
  options.threads = 0;
  EXPECT_THROW(VideoEncoder(Container::kWebm, 64, 64, {25, 1}, options), core::InputError);
}

TEST(VideoEncoder, RejectsFrameOfAnotherSize) {
  VideoEncoder encoder(Container::kMp4, 64, 48, {25, 1});
  try {
    encoder.Add(core::Image(64, 50));
    FAIL() << "a 64x50 frame was accepted by a 64x48 encoder";
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "video frame 0: size 64x50, expected 64x48");
  }
}

TEST(VideoEncoder, FinishWithoutFramesIsAnError) {
  VideoEncoder encoder(Container::kWebm, 64, 48, {25, 1});
  EXPECT_THROW(encoder.Finish(), core::InputError);
}

// One packet per frame, pts = frame index 0..n-1, duration one tick of 1/fps; a key frame every
// second (gop = fps): frames 0, 25, 50 for 60 frames at 25 fps with static content.
TEST(VideoEncoder, ExactConstantRateTimestampsAndOneKeyFramePerSecond) {
  for (Container container : {Container::kMp4, Container::kWebm}) {
    SCOPED_TRACE(std::string(ContainerName(container)));
    const EncodedVideo video = Encode(container, FlashFrames(64, 48, 60, -1), {25, 1});
    EXPECT_EQ(video.frame_count(), 60);
    EXPECT_EQ(video.width(), 64);
    EXPECT_EQ(video.height(), 48);
    EXPECT_DOUBLE_EQ(video.duration_s(), 2.4);
    ASSERT_EQ(video.packets().size(), 60u);
    std::vector<std::int64_t> pts;
    std::set<std::int64_t> keys;
    for (const EncodedPacket& packet : video.packets()) {
      pts.push_back(packet.pts);
      EXPECT_EQ(packet.duration, 1);
      EXPECT_LE(packet.dts, packet.pts);
      if (packet.key) keys.insert(packet.pts);
    }
    std::sort(pts.begin(), pts.end());
    for (int i = 0; i < 60; ++i) EXPECT_EQ(pts[i], i);
    EXPECT_EQ(keys, (std::set<std::int64_t>{0, 25, 50}));
  }
}

TEST(VideoEncoder, SameFramesGiveByteIdenticalPackets) {
  const std::vector<core::Image> frames = MovingSquare(96, 64, 20);
  for (Container container : {Container::kMp4, Container::kWebm}) {
    SCOPED_TRACE(std::string(ContainerName(container)));
    const EncodedVideo first = Encode(container, frames, {50, 1});
    const EncodedVideo second = Encode(container, frames, {50, 1});
    ASSERT_EQ(first.packets().size(), second.packets().size());
    for (std::size_t i = 0; i < first.packets().size(); ++i) {
      EXPECT_EQ(first.packets()[i].data, second.packets()[i].data) << "packet " << i;
      EXPECT_EQ(first.packets()[i].pts, second.packets()[i].pts);
      EXPECT_EQ(first.packets()[i].dts, second.packets()[i].dts);
    }
  }
}

// BT.601 limited range is inverted exactly by the decoder's conversion, so a flat colour comes
// back as itself up to 8-bit rounding and compression: within 6 levels per channel at crf 20/32.
TEST(VideoEncoder, FlatColoursSurviveTheRoundTrip) {
  const plavis::testing::TempDir dir;
  for (Container container : {Container::kMp4, Container::kWebm}) {
    SCOPED_TRACE(std::string(ContainerName(container)));
    std::vector<core::Image> frames = {
        core::Image(64, 64, {200, 60, 30}), core::Image(64, 64, {255, 255, 255}),
        core::Image(64, 64, {0, 0, 0}), core::Image(64, 64, {128, 128, 128})};
    const EncodedVideo video = Encode(container, frames, {25, 1});
    const auto path = dir / ("colours." + std::string(ContainerName(container)));
    WriteStimulus(path, video, nullptr);
    const DecodeReport report = DecodeBack(path, nullptr, /*keep_frames=*/true);
    ASSERT_EQ(report.frames.size(), frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const core::Rgb expected = frames[i].at(32, 32);
      const core::Rgb actual = report.frames[i].at(32, 32);
      EXPECT_NEAR(actual.r, expected.r, kFlatColourTolerance) << "frame " << i;
      EXPECT_NEAR(actual.g, expected.g, kFlatColourTolerance) << "frame " << i;
      EXPECT_NEAR(actual.b, expected.b, kFlatColourTolerance) << "frame " << i;
    }
  }
}

}  // namespace
}  // namespace plavis::stimuli
