#include "tracker/model/preview.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"

namespace plavis::tracker {
namespace {

constexpr core::Rgb kBlack = {0, 0, 0};
constexpr core::Rgb kWhite = {255, 255, 255};
// The ink centroid of a dot drawn on whole pixels, centred where the hand computation says: exact
// up to double rounding of the weighted sums.
constexpr double kCentroidRounding_px = 1e-9;

bool Same(const core::Rgb& a, const core::Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

/// Views of 100 × 80 px at 0.5 mm/px without labels: the front view spans x 0..100, the
/// profile 100..200, and the centre of each view is at (50, 40) and (150, 40) in continuous
/// pixel coordinates (pixel (i, j) covers [i, i + 1) × [j, j + 1)).
PreviewOptions Small() {
  PreviewOptions o;
  o.view_width = 100;
  o.view_height = 80;
  o.mm_per_px = 0.5;
  o.labels = false;
  return o;
}

struct Centroid {
  double x = 0, y = 0, weight = 0;
};
/// Ink-weighted centre (255 − red channel, for black ink) of the pixels in [x0, x1) × [y0, y1).
Centroid InkCentroid(const core::Image& image, int x0, int y0, int x1, int y1) {
  Centroid c;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const double w = 255 - image.at(x, y).r;
      c.x += w * (x + 0.5);
      c.y += w * (y + 0.5);
      c.weight += w;
    }
  }
  if (c.weight > 0) c.x /= c.weight, c.y /= c.weight;
  return c;
}

std::vector<ModelPoint> OnePoint() { return {{"P", {}}}; }

TEST(RenderPreview, APointAtTheOriginLandsAtTheCentreOfEachView) {
  const Eigen::Matrix3Xd origin = Eigen::Matrix3Xd::Zero(3, 1);
  const core::Image image = RenderPreview(OnePoint(), {{origin, kBlack}}, "", Small());
  ASSERT_EQ(image.width, 200);
  ASSERT_EQ(image.height, 80);
  // The four pixels around (50, 40) have their centres 0.71 px from the dot's: fully inked.
  for (int x : {49, 50}) {
    for (int y : {39, 40}) EXPECT_TRUE(Same(image.at(x, y), kBlack)) << x << "," << y;
  }
  const Centroid front = InkCentroid(image, 0, 0, 99, 80);
  EXPECT_NEAR(front.x, 50, kCentroidRounding_px);
  EXPECT_NEAR(front.y, 40, kCentroidRounding_px);
  const Centroid profile = InkCentroid(image, 101, 0, 200, 80);
  EXPECT_NEAR(profile.x, 150, kCentroidRounding_px);
  EXPECT_NEAR(profile.y, 40, kCentroidRounding_px);
  // Everything else is white, but for the 1 px rule between the views (column 100).
  EXPECT_TRUE(Same(image.at(10, 10), kWhite));
  EXPECT_TRUE(Same(image.at(56, 40), kWhite));  // 5.5 px from the centre: beyond the 2.2 px dot
  EXPECT_FALSE(Same(image.at(100, 10), kWhite));
}

TEST(RenderPreview, FrontViewHasTheSpeakersLeftOnTheRightAndProfileLooksRight) {
  PreviewOptions o = Small();
  o.centre_mm = Eigen::Vector3d::Zero();
  // (4.5, -2, 3) mm: front u = 50 + 4.5 / 0.5 = 59, v = 40 + 2 / 0.5 = 44;
  // profile u = 150 + 3 / 0.5 = 156, same v.
  const Eigen::Matrix3Xd p = Eigen::Vector3d(4.5, -2, 3);
  const core::Image image = RenderPreview(OnePoint(), {{p, kBlack}}, "", o);
  const Centroid front = InkCentroid(image, 0, 0, 99, 80);
  EXPECT_NEAR(front.x, 59, kCentroidRounding_px);
  EXPECT_NEAR(front.y, 44, kCentroidRounding_px);
  const Centroid profile = InkCentroid(image, 101, 0, 200, 80);
  EXPECT_NEAR(profile.x, 156, kCentroidRounding_px);
  EXPECT_NEAR(profile.y, 44, kCentroidRounding_px);
}

TEST(RenderPreview, ATitleBandMovesTheViewsDown36Px) {
  const core::Image image =
      RenderPreview(OnePoint(), {{Eigen::Matrix3Xd::Zero(3, 1), kBlack}}, "jaw1", Small());
  ASSERT_EQ(image.height, 36 + 80);
  const Centroid front = InkCentroid(image, 0, 36, 99, 116);
  EXPECT_NEAR(front.x, 50, kCentroidRounding_px);
  EXPECT_NEAR(front.y, 76, kCentroidRounding_px);
  // The title at font scale 2 (12 px a character, 14 px cap height, 4 more for descenders):
  // "jaw1" is (4 × 6 − 1) × 2 = 46 px wide, centred at x (200 − 46) / 2 = 77, top at
  // (36 − 14) / 2 = 11; its ink stays in [77, 123) × [11, 29).
  int x_min = 1000, x_max = -1, y_min = 1000, y_max = -1;
  for (int y = 0; y < 36; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (Same(image.at(x, y), kWhite)) continue;
      x_min = std::min(x_min, x), x_max = std::max(x_max, x);
      y_min = std::min(y_min, y), y_max = std::max(y_max, y);
    }
  }
  EXPECT_GE(x_min, 77);
  EXPECT_LT(x_max, 123);
  EXPECT_GE(y_min, 11);
  EXPECT_LT(y_max, 29);
  EXPECT_GT(x_max - x_min, 30);
}

TEST(RenderPreview, LaterLayersAreOnTopAndViewsClipTheirPoints) {
  PreviewOptions o = Small();
  o.centre_mm = Eigen::Vector3d::Zero();
  const core::Rgb red = {200, 0, 0}, blue = {0, 0, 200};
  const Eigen::Matrix3Xd origin = Eigen::Matrix3Xd::Zero(3, 1);
  const core::Image image = RenderPreview(OnePoint(), {{origin, red}, {origin, blue}}, "", o);
  EXPECT_TRUE(Same(image.at(50, 40), blue));
  EXPECT_TRUE(Same(image.at(150, 40), blue));
  // x = 24.75 mm → u = 99.5 at the front view's right edge: its dot would reach pixel 101
  // (centre 2 px away) but stops at the view; the profile's dot (z = 0) is at 150.
  const Eigen::Matrix3Xd edge = Eigen::Vector3d(24.75, 0, 0);
  const core::Image clipped = RenderPreview(OnePoint(), {{edge, kBlack}}, "", o);
  EXPECT_TRUE(Same(clipped.at(99, 40), kBlack));
  EXPECT_TRUE(Same(clipped.at(101, 40), kWhite));
}

TEST(RenderPreview, DrawsLipContoursAsClosedLoopsInNumberOrder) {
  PreviewOptions o = Small();
  o.centre_mm = Eigen::Vector3d::Zero();
  // A 10 mm square (20 px) in the front plane, listed out of order: 02, 00, 03, 01.
  const std::vector<ModelPoint> points = {
      {"lip_outer_02", {}}, {"lip_outer_00", {}}, {"lip_outer_03", {}}, {"lip_outer_01", {}}};
  Eigen::Matrix3Xd p(3, 4);
  p.col(1) = Eigen::Vector3d(-5, 5, 0);   // 00
  p.col(3) = Eigen::Vector3d(5, 5, 0);    // 01
  p.col(0) = Eigen::Vector3d(5, -5, 0);   // 02
  p.col(2) = Eigen::Vector3d(-5, -5, 0);  // 03
  const core::Image image = RenderPreview(points, {{p, kBlack}}, "", o);
  // Corners at u = 40, 60 and v = 30, 50. Edge midpoints are inked, including 03 → 00 (the
  // loop's closing side, at u = 40, v = 40); the centre is not (no diagonal 00 → 02). A 1.5 px
  // line on a pixel boundary covers the pixel centres 0.5 px either side by 0.75 + 0.5 − 0.5:
  // 75 % ink, red channel 255 × 0.25 = 64.
  EXPECT_EQ(image.at(49, 29).r, 64);  // top edge, v = 30
  EXPECT_EQ(image.at(49, 30).r, 64);
  EXPECT_EQ(image.at(59, 40).r, 64);  // right edge
  EXPECT_EQ(image.at(39, 40).r, 64);  // closing edge
  EXPECT_TRUE(Same(image.at(50, 40), kWhite));
  // The same points under other names are dots only.
  std::vector<ModelPoint> beads = points;
  for (auto& b : beads) b.name = "bead_" + b.name;
  const core::Image dots = RenderPreview(beads, {{p, kBlack}}, "", o);
  EXPECT_TRUE(Same(dots.at(49, 29), kWhite));
  EXPECT_TRUE(Same(dots.at(39, 29), kBlack));  // the corner dot at (40, 30)
}

TEST(RenderPreview, DrawsInvalidUtf8AsBoxesWithoutReadingPastTheText) {
  // "\xe2\x88" is a truncated 3-byte sequence: each byte becomes a missing-glyph box, so the
  // title is 2 glyphs, (2 × 6 − 1) × 2 = 22 px wide from x = (200 − 22) / 2 = 89.
  const core::Image image = RenderPreview(OnePoint(), {}, "\xe2\x88", Small());
  int x_min = 1000, x_max = -1;
  for (int y = 0; y < 36; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (!Same(image.at(x, y), kWhite)) x_min = std::min(x_min, x), x_max = std::max(x_max, x);
    }
  }
  EXPECT_EQ(x_min, 89);
  EXPECT_EQ(x_max, 110);
}

TEST(RenderPreview, RejectsMismatchedLayersAndBadOptions) {
  EXPECT_THROW(RenderPreview(OnePoint(), {{Eigen::Matrix3Xd::Zero(3, 2), kBlack}}, "", Small()),
               core::InputError);
  PreviewOptions o = Small();
  o.mm_per_px = 0;
  EXPECT_THROW(RenderPreview(OnePoint(), {}, "", o), core::InputError);
  o = Small();
  o.view_width = 4;
  EXPECT_THROW(RenderPreview(OnePoint(), {}, "", o), core::InputError);
}

/// One point at the origin whose jaw1 mode is (0, 2.5, 0) mm per σ: at ±2σ it moves ±5 mm =
/// ±10 px vertically.
ShapeModel OnePointModel() {
  Eigen::MatrixXd modes(3, 2);
  modes << 0, 0, 2.5, 0, 0, 1;
  return ShapeModel(OnePoint(), Eigen::VectorXd::Zero(3), modes, {"jaw1", "jaw2"});
}

TEST(RenderNomogram, BlueBelowGreyAtRestRedAboveForAnUpwardMode) {
  const core::Image image = RenderNomogram(OnePointModel(), "jaw1", 2, Small());
  // Title band 36 + views 80 + legend 30.
  ASSERT_EQ(image.width, 200);
  ASSERT_EQ(image.height, 146);
  // Front view centre (50, 76): neutral there, −2σ 10 px lower (v = 86), +2σ 10 px higher.
  for (int u : {50, 150}) {
    EXPECT_TRUE(Same(image.at(u, 76), kNomogramNeutral)) << u;
    EXPECT_TRUE(Same(image.at(u, 86), kNomogramMinus)) << u;
    EXPECT_TRUE(Same(image.at(u, 66), kNomogramPlus)) << u;
  }
  // The title "jaw1 ±2σ" is 8 characters (± and σ are one glyph each, not their UTF-8 bytes):
  // (8 × 6 − 1) × 2 = 94 px wide from x = (200 − 94) / 2 = 53.
  int x_min = 1000, x_max = -1;
  for (int y = 0; y < 36; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (!Same(image.at(x, y), kWhite)) x_min = std::min(x_min, x), x_max = std::max(x_max, x);
    }
  }
  EXPECT_GE(x_min, 53);
  EXPECT_LT(x_max, 147);
  EXPECT_GT(x_max - x_min, 80);
  // The legend band holds the three colours, in the order −σ, 0, +σ from left to right.
  int first[3] = {-1, -1, -1};
  const core::Rgb colours[3] = {kNomogramMinus, kNomogramNeutral, kNomogramPlus};
  for (int x = 0; x < image.width; ++x) {
    for (int y = 116; y < 146; ++y) {
      for (int k = 0; k < 3; ++k) {
        if (first[k] < 0 && Same(image.at(x, y), colours[k])) first[k] = x;
      }
    }
  }
  EXPECT_GE(first[0], 0);
  EXPECT_GT(first[1], first[0]);
  EXPECT_GT(first[2], first[1]);
}

TEST(RenderNomogram, NamesTheKnownParametersForAnUnknownOne) {
  try {
    RenderNomogram(OnePointModel(), "lips9", 2, Small());
    FAIL() << "expected InputError";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'lips9' (the model has: jaw1, jaw2)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(RenderNomogram(OnePointModel(), "jaw1", NAN, Small()), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
