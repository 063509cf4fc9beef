// The cross-fade's frames and the preview picture (stimuli/set/crossfade.h) on 1 × 1 and 2 × 1
// images whose mixtures are worked out by hand.
#include "stimuli/set/crossfade.h"

#include <gtest/gtest.h>

namespace plavis::stimuli {
namespace {

std::vector<core::Image> Frames(std::initializer_list<core::Rgb> colours, int width = 1) {
  std::vector<core::Image> frames;
  for (const core::Rgb& c : colours) frames.emplace_back(width, 1, c);
  return frames;
}

void ExpectRgb(const core::Rgb& c, int r, int g, int b) {
  EXPECT_EQ(int(c.r), r);
  EXPECT_EQ(int(c.g), g);
  EXPECT_EQ(int(c.b), b);
}

TEST(Crossfade, NaturalThenALinearFadeThenPointLight) {
  // Five point-light frames over two natural ones (each held 2 frames): w(f) = clamp((f / 4 −
  // 1/4) / (1/2), 0, 1) = 0, 0, 1/2, 1, 1.
  const auto natural = Frames({{200, 100, 0}, {100, 50, 0}});
  const auto plf = Frames({{0, 100, 200}, {0, 100, 200}, {0, 100, 200}, {0, 100, 200}, {9, 9, 9}});
  ExpectRgb(CrossfadeFrame(natural, plf, 0, 2).pixels[0], 200, 100, 0);
  ExpectRgb(CrossfadeFrame(natural, plf, 1, 2).pixels[0], 200, 100, 0);
  // Natural frame 2 / 2 = 1 half and half with plf: (50, 75, 100).
  ExpectRgb(CrossfadeFrame(natural, plf, 2, 2).pixels[0], 50, 75, 100);
  ExpectRgb(CrossfadeFrame(natural, plf, 3, 2).pixels[0], 0, 100, 200);
  ExpectRgb(CrossfadeFrame(natural, plf, 4, 2).pixels[0], 9, 9, 9);
  // Four frames: w(1) = (1/3 − 1/4) / (1/2) = 1/6, round(200 × 5/6) = 167, round(200 / 6) = 33.
  const auto plf4 = Frames({{0, 0, 200}, {0, 0, 200}, {0, 0, 200}, {0, 0, 200}});
  ExpectRgb(CrossfadeFrame(natural, plf4, 1, 2).pixels[0], 167, 83, 33);
}

TEST(Crossfade, PreviewIsTheMiddleFrameNaturalThenPointLight) {
  // Five plf frames: the middle one is 5 / 2 = 2, shown beside natural frame 2 / 2 = 1.
  const auto natural = Frames({{1, 1, 1}, {2, 2, 2}, {3, 3, 3}}, 2);
  const auto plf = Frames({{10, 0, 0}, {11, 0, 0}, {12, 0, 0}, {13, 0, 0}, {14, 0, 0}}, 1);
  const core::Image sheet = PreviewSheet(natural, plf, 2);
  ASSERT_EQ(sheet.width, 3);
  ASSERT_EQ(sheet.height, 1);
  ExpectRgb(sheet.at(0, 0), 2, 2, 2);
  ExpectRgb(sheet.at(1, 0), 2, 2, 2);
  ExpectRgb(sheet.at(2, 0), 12, 0, 0);
}

}  // namespace
}  // namespace plavis::stimuli
