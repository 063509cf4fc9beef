// Tests of the frame source (tracker/track/frame_source.h): a folder of numbered PNGs with
// known pixels (numerical order, not lexical), videos made by the ffmpeg tool (lossless FFV1:
// exact pixels; H.264 MP4: count, rate and colours within the codec's error), and the errors.

#include "tracker/track/frame_source.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/image.h"
#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

// The frame rate read back from the stream's time base as a double.
constexpr double kFpsRounding = 1e-9;
// Lossless H.264 in YUV 4:4:4: only the RGB ↔ YUV conversion rounds (a few levels).
constexpr double kYuvRoundingLevels = 3;

/// Frame k: 16×8 pixels; pixel (x, y) = (10k + x, 7y, 200 − k), distinct per frame and pixel.
core::Image Pattern(int k) {
  core::Image image(16, 8);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 16; ++x) {
      image.at(x, y) = {static_cast<std::uint8_t>(10 * k + x), static_cast<std::uint8_t>(7 * y),
                        static_cast<std::uint8_t>(200 - k)};
    }
  }
  return image;
}

std::string Message(const std::filesystem::path& path) {
  try {
    FrameSource::Open(path);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FrameSource, ReadsAFolderOfNumberedImagesInNumericalOrder) {
  testing::TempDir dir;
  // Names whose lexical order (f10 < f2 < f9) differs from the numerical one.
  core::WritePng(dir / "f2.png", Pattern(1));
  core::WritePng(dir / "f10.png", Pattern(2));
  core::WritePng(dir / "f1.png", Pattern(0));
  testing::WriteText(dir / "notes.txt", "not a frame\n");
  FrameSourceOptions options;
  options.folder_fps = 25;
  FrameSource source = FrameSource::Open(dir.path(), options);
  EXPECT_TRUE(source.is_folder());
  EXPECT_EQ(source.frame_count(), 3);
  EXPECT_EQ(source.fps(), 25.0);
  EXPECT_EQ(source.width(), 16);
  EXPECT_EQ(source.height(), 8);
  cv::Mat frame;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(source.Next(frame)) << k;
    ASSERT_EQ(frame.type(), CV_8UC3);
    const cv::Vec3b p = frame.at<cv::Vec3b>(5, 3);  // row 5, column 3: R = 10k + 3, G = 35
    EXPECT_EQ(p[2], 10 * k + 3) << k;               // BGR: R last
    EXPECT_EQ(p[1], 35) << k;
    EXPECT_EQ(p[0], 200 - k) << k;
  }
  EXPECT_FALSE(source.Next(frame));
  EXPECT_EQ(source.frames_read(), 3);
  const core::Image back = ToImage(frame);
  EXPECT_EQ(back.at(15, 7).r, 20 + 15);
}

TEST(FrameSource, FolderErrorsNameTheFiles) {
  testing::TempDir dir;
  EXPECT_NE(Message(dir.path()).find("no image in the folder"), std::string::npos);
  core::WritePng(dir / "frame_01.png", Pattern(0));
  core::WritePng(dir / "frame_1.png", Pattern(1));
  const std::string twice = Message(dir.path());
  EXPECT_NE(twice.find("two images with the frame number 1"), std::string::npos) << twice;
  std::filesystem::remove(dir / "frame_1.png");
  core::WritePng(dir / "last.png", Pattern(1));
  EXPECT_NE(Message(dir.path()).find("last.png: an image of a frame folder must have a frame"),
            std::string::npos);
  std::filesystem::remove(dir / "last.png");
  core::WritePng(dir / "frame_02.png", core::Image(4, 4));
  FrameSource source = FrameSource::Open(dir.path());
  EXPECT_FALSE(source.fps().has_value());
  cv::Mat frame;
  ASSERT_TRUE(source.Next(frame));
  try {
    source.Next(frame);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_02.png: 4×4 pixels, but the first frame has 16×8"),
              std::string::npos)
        << e.what();
  }
  FrameSourceOptions bad;
  bad.folder_fps = 0;
  EXPECT_THROW(FrameSource::Open(dir.path(), bad), core::InputError);
}

/// Writes frames 0..n−1 as PNGs and encodes them with the ffmpeg tool.
void Encode(const testing::TempDir& dir, int n, const std::string& args, const std::string& name) {
  std::filesystem::create_directories(dir / "png");
  for (int k = 0; k < n; ++k) {
    core::WritePng(dir.path() / "png" / (std::to_string(k) + ".png"), Pattern(k));
  }
  const std::string command = "ffmpeg -loglevel error -y -framerate 25 -i '" +
                              (dir.path() / "png" / "%d.png").string() + "' " + args + " '" +
                              (dir / name).string() + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

TEST(FrameSource, DecodesALosslessVideoExactly) {
  testing::TempDir dir;
  Encode(dir, 5, "-c:v ffv1 -pix_fmt bgr0", "v.mkv");
  FrameSource source = FrameSource::Open(dir / "v.mkv");
  EXPECT_FALSE(source.is_folder());
  EXPECT_EQ(source.width(), 16);
  EXPECT_EQ(source.height(), 8);
  EXPECT_NEAR(*source.fps(), 25.0, kFpsRounding);
  cv::Mat frame;
  int k = 0;
  while (source.Next(frame)) {
    const core::Image expected = Pattern(k);
    const core::Image actual = ToImage(frame);
    for (std::size_t i = 0; i < expected.pixels.size(); ++i) {
      ASSERT_EQ(actual.pixels[i].r, expected.pixels[i].r) << k << " " << i;
      ASSERT_EQ(actual.pixels[i].g, expected.pixels[i].g) << k << " " << i;
      ASSERT_EQ(actual.pixels[i].b, expected.pixels[i].b) << k << " " << i;
    }
    ++k;
  }
  EXPECT_EQ(k, 5);
}

TEST(FrameSource, ReadsAnMp4WithItsFrameCountAndRate) {
  testing::TempDir dir;
  Encode(dir, 12, "-c:v libx264 -pix_fmt yuv444p -crf 0", "v.mp4");
  FrameSource source = FrameSource::Open(dir / "v.mp4");
  EXPECT_EQ(source.frame_count(), 12);
  EXPECT_NEAR(*source.fps(), 25.0, kFpsRounding);
  cv::Mat frame;
  int k = 0;
  while (source.Next(frame)) {
    // Lossless H.264 in YUV 4:4:4: only the RGB ↔ YUV conversion rounds (a few levels).
    const cv::Vec3b p = frame.at<cv::Vec3b>(4, 8);
    EXPECT_NEAR(p[2], 10 * k + 8, kYuvRoundingLevels) << k;  // BGR: R last
    EXPECT_NEAR(p[1], 28, kYuvRoundingLevels) << k;
    EXPECT_NEAR(p[0], 200 - k, kYuvRoundingLevels) << k;
    ++k;
  }
  EXPECT_EQ(k, 12);
}

TEST(FrameSource, UnreadableVideosAreInputErrorsNamingTheFile) {
  testing::TempDir dir;
  EXPECT_NE(Message(dir / "missing.mp4").find("missing.mp4: no such video or folder"),
            std::string::npos);
  testing::WriteText(dir / "text.mp4", "this is not a video\n");
  const std::string message = Message(dir / "text.mp4");
  EXPECT_NE(message.find("text.mp4: "), std::string::npos) << message;
}

}  // namespace
}  // namespace plavis::tracker
