#include "core/image.h"

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::core {
namespace {

namespace fs = std::filesystem;
using plavis::testing::TempDir;
using plavis::testing::WriteText;

bool Same(const Rgb& a, const Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

/// 3 × 2, every pixel different, with the extremes 0 and 255 in each channel.
Image Small() {
  Image image(3, 2);
  image.at(0, 0) = {255, 0, 0};
  image.at(1, 0) = {0, 255, 0};
  image.at(2, 0) = {0, 0, 255};
  image.at(0, 1) = {0, 0, 0};
  image.at(1, 1) = {255, 255, 255};
  image.at(2, 1) = {12, 34, 56};
  return image;
}

/// Writes a PNG of another colour type with libpng's simplified API (an independent writer).
void WriteWithLibpng(const fs::path& path, int width, int height, png_uint_32 format,
                     const std::vector<unsigned char>& bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = format;
  ASSERT_NE(png_image_write_to_file(&image, path.c_str(), 0, bytes.data(), 0, nullptr), 0)
      << image.message;
}

TEST(Image, FillsWithTheGivenColourRowMajor) {
  Image image(4, 3, {1, 2, 3});
  EXPECT_EQ(image.pixels.size(), 12u);
  EXPECT_TRUE(Same(image.at(3, 2), {1, 2, 3}));
  image.at(1, 2) = {9, 9, 9};
  EXPECT_TRUE(Same(image.pixels[2 * 4 + 1], {9, 9, 9}));
  EXPECT_THROW(Image(-1, 2), Error);
}

TEST(Png, RoundTripIsExact) {
  TempDir dir;
  const Image image = Small();
  WritePng(dir / "small.png", image);
  const Image back = ReadPng(dir / "small.png");
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) EXPECT_TRUE(Same(back.at(x, y), image.at(x, y))) << x << "," << y;
  }
  // Written under a temporary name and renamed: nothing else is left in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Png, StartsWithTheSignatureAndAnRgbHeader) {
  TempDir dir;
  WritePng(dir / "small.png", Small());
  const std::string bytes = ReadFile(dir / "small.png");
  ASSERT_GT(bytes.size(), 33u);
  // PNG signature (ISO 15948, 5.2), then the IHDR chunk: length 13, "IHDR", width 3 and height
  // 2 as big-endian 32-bit, bit depth 8, colour type 2 (truecolour), no interlace.
  const unsigned char expected[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0,
                                    0,    13,  'I', 'H', 'D',  'R',  0,    0,    0, 3,
                                    0,    0,   0,   2,   8,    2,    0,    0,    0};
  for (std::size_t i = 0; i < sizeof(expected); ++i) {
    EXPECT_EQ(static_cast<unsigned char>(bytes[i]), expected[i]) << "byte " << i;
  }
}

TEST(Png, ReadsGrayAndRgbaAsRgb) {
  TempDir dir;
  // Gray 2 × 1: 0 and 200 → (0, 0, 0) and (200, 200, 200).
  WriteWithLibpng(dir / "gray.png", 2, 1, PNG_FORMAT_GRAY, {0, 200});
  const Image gray = ReadPng(dir / "gray.png");
  ASSERT_EQ(gray.width, 2);
  EXPECT_TRUE(Same(gray.at(0, 0), {0, 0, 0}));
  EXPECT_TRUE(Same(gray.at(1, 0), {200, 200, 200}));
  // RGBA: alpha is dropped, not composited (a transparent pixel keeps its colour).
  WriteWithLibpng(dir / "rgba.png", 2, 1, PNG_FORMAT_RGBA, {10, 20, 30, 0, 40, 50, 60, 255});
  const Image rgba = ReadPng(dir / "rgba.png");
  ASSERT_EQ(rgba.width, 2);
  EXPECT_TRUE(Same(rgba.at(0, 0), {10, 20, 30}));
  EXPECT_TRUE(Same(rgba.at(1, 0), {40, 50, 60}));
}

TEST(Png, ReadingANonPngNamesTheFile) {
  TempDir dir;
  const fs::path path = dir / "not-an-image.png";
  WriteText(path, "this is text, not a PNG file\n");
  try {
    ReadPng(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a PNG"), std::string::npos) << e.what();
  }
}

TEST(Png, ReadingATruncatedPngNamesTheFileAndLibpngsReason) {
  TempDir dir;
  WritePng(dir / "whole.png", Small());
  const std::string bytes = ReadFile(dir / "whole.png");
  const fs::path cut = dir / "cut.png";
  WriteText(cut, bytes.substr(0, 40));  // signature, IHDR and a few bytes of IDAT
  try {
    ReadPng(cut);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(cut.string() + ": invalid PNG: "), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReadPng(dir / "missing.png"), InputError);
}

TEST(Png, WriteFailuresNameTheFileAndLeaveNothing) {
  TempDir dir;
  Image bad = Small();
  bad.pixels.pop_back();
  try {
    WritePng(dir / "bad.png", bad);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "bad.png").string()), std::string::npos);
  }
  // A width over libpng's limit (10^6 px) fails inside libpng: its message comes through the
  // error callback and the temporary file is removed.
  Image wide;
  wide.width = 1'000'001;
  wide.height = 1;
  wide.pixels.assign(1'000'001, Rgb{});
  try {
    WritePng(dir / "wide.png", wide);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "wide.png").string() + ": cannot write PNG: "), std::string::npos)
        << what;
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace plavis::core
