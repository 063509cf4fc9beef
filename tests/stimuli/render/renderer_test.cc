// Tests of the renderers (stimuli/render). Expected pixels are computed by hand from the pinhole
// of the view (focal = px_per_mm · distance_mm, principal point at the image centre, pixel
// (i, j) centred at (u, v) = (i, j)) and GL's rule that a pixel is covered when its centre is
// inside the primitive; every edge is placed on a half-integer so that no centre is on an edge.

#include "stimuli/render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

// Projections computed by hand and by the camera's P in double (values up to a few hundred px):
// double rounding only.
constexpr double kProjectionRounding_px = 1e-9;

// A 64 × 48 window, no yaw, 2 px/mm at 1 m: u0 = 31.5, v0 = 23.5, focal 2000 px.
View SmallView() {
  View v;
  v.width = 64;
  v.height = 48;
  v.yaw_deg = 0;
  v.pitch_deg = 0;
  v.px_per_mm = 2;
  v.centre = Eigen::Vector3d(0, 0, 0);
  v.distance_mm = 1000;
  return v;
}

// A quad x ∈ [x0, x1], y ∈ [y0, y1] in the plane z, facing +z (counter-clockwise from +z).
RenderMesh Quad(double x0, double x1, double y0, double y1, double z) {
  RenderMesh m;
  m.vertices.resize(3, 4);
  m.vertices << x0, x1, x1, x0, y0, y0, y1, y1, z, z, z, z;
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.uv.resize(2, 4);
  m.uv << 0, 1, 1, 0, 1, 1, 0, 0;  // (0, 0) at the top-left corner (x0, y1)
  return m;
}

// Flat lighting: the surface colour exactly (ambient 1, no directional light, no specular).
Lighting Flat() {
  Lighting l;
  l.ambient = 1;
  l.key_intensity = 0;
  l.fill_intensity = 0;
  l.specular = 0;
  l.grey = 1;
  return l;
}

int CountWhite(const core::Image& image) {
  int n = 0;
  for (const core::Rgb& p : image.pixels) n += p.r == 255 && p.g == 255 && p.b == 255;
  return n;
}

TEST(ViewCamera, ProjectsByTheHandComputedPinhole) {
  const tracker::Camera camera = ViewCamera(SmallView());
  // The centre at the image centre; 10 mm right → 20 px; 10 mm up → 20 px up; 100 mm nearer
  // (depth 900 mm) 10 mm right → 2000 · 10 / 900 px.
  auto project = [&](double x, double y, double z) {
    return tracker::Project(camera.P, Eigen::Vector3d(x, y, z)).value();
  };
  EXPECT_NEAR(project(0, 0, 0).x(), 31.5, kProjectionRounding_px);
  EXPECT_NEAR(project(0, 0, 0).y(), 23.5, kProjectionRounding_px);
  EXPECT_NEAR(project(10, 0, 0).x(), 51.5, kProjectionRounding_px);
  EXPECT_NEAR(project(0, 10, 0).y(), 3.5, kProjectionRounding_px);
  EXPECT_NEAR(project(10, 0, 100).x(), 31.5 + 20000.0 / 900, kProjectionRounding_px);
  EXPECT_TRUE(
      testing::MatrixNear(ViewCameraPosition(SmallView()), Eigen::Vector3d(0, 0, 1000), 1e-9));
}

TEST(ViewCamera, YawTurnsTheNoseTowardsTheImageLeft) {
  View v = SmallView();
  v.yaw_deg = -10;
  // A nose tip 100 mm in front of the centre moves by 100 sin(10°) mm to the left (towards −x),
  // at depth 1000 − 100 cos(10°).
  const Eigen::Vector2d uv = tracker::Project(ViewCamera(v).P, Eigen::Vector3d(0, 0, 100)).value();
  const double s = std::sin(10 * M_PI / 180), c = std::cos(10 * M_PI / 180);
  EXPECT_NEAR(uv.x(), 31.5 - 2000 * 100 * s / (1000 - 100 * c), kProjectionRounding_px);
  EXPECT_NEAR(uv.y(), 23.5, kProjectionRounding_px);
  // The camera looks at the turned face from the front: it sits at 1000 (sin 10°, 0, cos 10°).
  EXPECT_TRUE(
      testing::MatrixNear(ViewCameraPosition(v), Eigen::Vector3d(1000 * s, 0, 1000 * c), 1e-9));
}

TEST(VertexNormals, CounterClockwiseTriangleFacesPlusZ) {
  Eigen::Matrix3Xf v(3, 4);
  v << 0, 1, 0, 5, 0, 0, 1, 5, 0, 0, 0, 5;
  const Eigen::Matrix3Xf n = VertexNormals(v, {{0, 1, 2}});
  EXPECT_FLOAT_EQ(n(2, 0), 1);
  EXPECT_FLOAT_EQ(n(2, 1), 1);
  EXPECT_FLOAT_EQ(n.col(3).norm(), 0);  // in no triangle
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override { renderer_ = std::make_unique<Renderer>(SmallView()); }
  std::unique_ptr<Renderer> renderer_;
};

TEST_F(RendererTest, QuadCoversTheHandComputedPixels) {
  // x ∈ [−10, 10] mm → u ∈ [11.5, 51.5] → columns 12 … 51 (40); y ∈ [−5, 5] → v ∈ [13.5, 33.5]
  // → rows 14 … 33 (20): 800 pixels.
  const core::Image image = renderer_->Gouraud(Quad(-10, 10, -5, 5, 0), Flat());
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      const bool inside = x >= 12 && x <= 51 && y >= 14 && y <= 33;
      ASSERT_EQ(image.at(x, y).r, inside ? 255 : 0) << "pixel " << x << "," << y;
    }
  }
  EXPECT_EQ(CountWhite(image), 800);
}

TEST_F(RendererTest, PointInFrontOfAQuadIsATwoByTwoSquare) {
  PointLightPoints points;
  // 5 mm in front of the quad (depth 995 mm): u = 31.5 + 2000 · 4.975 / 995 = 41.5 → columns 41
  // and 42; v = 23.5 → rows 23 and 24.
  points.flesh.resize(3, 1);
  points.flesh << 4.975, 0, 5;
  points.normals.resize(3, 1);
  points.normals << 0, 0, 1;
  const core::Image image = renderer_->PointLight(Quad(-10, 10, -5, 5, 0), points);
  EXPECT_EQ(CountWhite(image), 4);
  for (int x : {41, 42}) {
    for (int y : {23, 24}) EXPECT_EQ(image.at(x, y).r, 255) << x << "," << y;
  }
}

TEST_F(RendererTest, PointBehindTheQuadOrFacingAwayIsNotDrawn) {
  PointLightPoints behind;
  behind.flesh.resize(3, 1);
  behind.flesh << 0, 0, -5;
  behind.normals.resize(3, 1);
  behind.normals << 0, 0, 1;
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), behind)), 0);
  PointLightPoints away = behind;
  away.flesh << 0, 0, 5;
  away.normals << 0, 0, -1;
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), away)), 0);
  // The same point facing the camera is drawn; outside the quad a hidden point shows.
  away.normals << 0, 0.6, 0.8;
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), away)), 4);
  behind.flesh << 15, 0, -5;  // beyond the quad's right edge
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), behind)), 4);
}

TEST_F(RendererTest, PointOnTheSurfaceIsNotHiddenByItsOwnTriangles) {
  PointLightPoints on;
  on.flesh.resize(3, 1);
  on.flesh << 0.25, 0.25, 0;
  on.normals.resize(3, 1);
  on.normals << 0, 0, 1;
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), on)), 4);
}

TEST_F(RendererTest, IncisorsAreDepthTestedButNotFacingTested) {
  PointLightPoints points;
  points.incisors.resize(3, 2);
  points.incisors << 0, 15, 0, 0, -5, -5;  // the first behind the quad, the second beside it
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), points)), 4);
  PointLightOptions no_incisors;
  no_incisors.draw_incisors = false;
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), points, no_incisors)), 0);
}

TEST_F(RendererTest, LitPixelsAreFourPerVisiblePoint) {
  // A 5 × 4 grid, 4 mm (8 px) apart, 2 mm in front of the quad, except the last column (i = 4,
  // 9, 14, 19), 2 mm behind it; points i = 0, 3, 6, 9, 12, 15, 18 face away. Hidden or away:
  // 4 + 7 − 1 (i = 9 is both) = 10, so 10 points are visible.
  PointLightPoints points;
  points.flesh.resize(3, 20);
  points.normals.resize(3, 20);
  int expected_visible = 0;
  for (int i = 0; i < 20; ++i) {
    const int col = i % 5, row = i / 5;
    const bool behind = col == 4;
    const bool away = i % 3 == 0;
    points.flesh.col(i) << -8 + 4 * col, -6 + 4 * row, behind ? -2 : 2;
    points.normals.col(i) << 0, 0, away ? -1 : 1;
    expected_visible += !behind && !away;
  }
  ASSERT_EQ(expected_visible, 10);
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-12, 12, -10, 10, 0), points)), 4 * 10);
}

TEST_F(RendererTest, NormalsComeFromTheNearestMeshVertexWhenNotGiven) {
  RenderMesh quad = Quad(-10, 10, -5, 5, 0);
  quad.normals.resize(3, 4);
  quad.normals << 0, 0, 0, 0, 0, 0, 0, 0, -1, -1, 1, 1;  // bottom corners face away
  PointLightPoints points;
  points.flesh.resize(3, 2);
  points.flesh << -9, -9, -4, 4, 1, 1;  // near the bottom-left, then the top-left corner
  EXPECT_EQ(CountWhite(renderer_->PointLight(quad, points)), 4);
}

TEST_F(RendererTest, DotSizeInMillimetresAndClassicRoundDots) {
  PointLightPoints points;
  points.flesh.resize(3, 1);
  points.flesh << 0, 0, 5;
  points.normals.resize(3, 1);
  points.normals << 0, 0, 1;
  PointLightOptions options;
  options.dot_mm = 2;  // 4 px at 2 px/mm, centred on a pixel corner: 4 × 4 pixels
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), points, options)), 16);
  options = {};
  options.layout = PointLightOptions::Layout::kClassic;
  options.dot_px = 6;
  // A disc of diameter 6 px centred on a pixel corner: the pixel centres (±0.5, ±1.5, ±2.5)²
  // within radius 3: 4 × (|x|,|y|) in {(.5,.5),(.5,1.5),(1.5,.5),(1.5,1.5),(.5,2.5),(2.5,.5),
  // (1.5,2.5),(2.5,1.5)} = 32 pixels (2.5² + 2.5² = 12.5 > 9 is out).
  EXPECT_EQ(CountWhite(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), points, options)), 32);
}

TEST_F(RendererTest, TextureTopLeftTexelIsAtTheQuadsTopLeft) {
  core::Image texture(2, 2, {0, 0, 255});
  texture.at(0, 0) = {255, 0, 0};
  texture.at(1, 1) = {0, 255, 0};
  RenderMesh quad = Quad(-10, 10, -5, 5, 0);
  quad.texture = &texture;
  const core::Image image = renderer_->Textured(quad, Flat());
  // Magnified 20 ×, clamped: the corner pixels take the corner texels exactly.
  EXPECT_EQ(image.at(12, 14).r, 255);
  EXPECT_EQ(image.at(12, 14).g, 0);
  EXPECT_EQ(image.at(51, 33).g, 255);
  EXPECT_EQ(image.at(51, 33).r, 0);
  EXPECT_EQ(image.at(51, 14).b, 255);
  EXPECT_EQ(image.at(0, 0).b, 0);  // background
}

TEST_F(RendererTest, BeadIsAHandSizedDiscOnTheSurface) {
  Bead bead;
  bead.position = Eigen::Vector3d(0, 0, 0);
  bead.radius_mm = 1.5;  // diameter 2 · 1.5 · 2000 / 1000 = 6 px: the 32-pixel disc above
  bead.colour = {10, 20, 250};
  const core::Image image = renderer_->Textured(Quad(-10, 10, -5, 5, 0), Flat(), {bead});
  int bead_pixels = 0;
  for (const core::Rgb& p : image.pixels) bead_pixels += p.r == 10 && p.g == 20 && p.b == 250;
  EXPECT_EQ(bead_pixels, 32);
}

TEST(Renderer, BothBackendsGiveTheSameImages) {
  std::unique_ptr<Renderer> egl, osmesa;
  try {
    egl = std::make_unique<Renderer>(SmallView(), GlBackend::kEgl);
    osmesa = std::make_unique<Renderer>(SmallView(), GlBackend::kOsMesa);
  } catch (const core::Error& e) {
    GTEST_SKIP() << "needs both backends: " << e.what();
  }
  // A lit sphere (UV grid) and points on it.
  RenderMesh sphere;
  const int rings = 16, segments = 24;
  sphere.vertices.resize(3, (rings + 1) * segments);
  for (int r = 0; r <= rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const double theta = M_PI * r / rings, phi = 2 * M_PI * s / segments;
      sphere.vertices.col(r * segments + s) << 9 * std::sin(theta) * std::cos(phi),
          9 * std::cos(theta), 9 * std::sin(theta) * std::sin(phi);
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      sphere.triangles.push_back({a, a + segments, b});
      sphere.triangles.push_back({b, a + segments, b + segments});
    }
  }
  PointLightPoints points;
  points.flesh = sphere.vertices.cast<double>();
  const core::Image a = egl->Gouraud(sphere), b = osmesa->Gouraud(sphere);
  const core::Image c = egl->PointLight(sphere, points), d = osmesa->PointLight(sphere, points);
  int lit = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    ASSERT_EQ(a.pixels[i].r, b.pixels[i].r) << "Gouraud pixel " << i;
    ASSERT_EQ(c.pixels[i].r, d.pixels[i].r) << "point-light pixel " << i;
    lit += c.pixels[i].r == 255;
  }
  EXPECT_GT(lit, 40);  // about half of the 408 vertices face the camera, several overlap
}

TEST(SelectPointLightPoints, ClassicLayoutKeepsAboutThirtyPoints) {
  std::vector<tracker::ModelPoint> labels;
  auto add = [&](const std::string& name, std::vector<std::string> groups, int count) {
    for (int i = 0; i < count; ++i) labels.push_back({name + std::to_string(i), groups});
  };
  add("lip_outer_", {"lips", "upper_lip"}, 16);  // every second: 8
  add("lip_inner_", {"lips"}, 12);               // none
  add("jaw_", {"bead", "jaw_line"}, 17);         // 9
  add("chin_", {"bead", "chin"}, 14);            // 4
  add("cheek_", {"bead", "cheek"}, 76);          // 10
  add("forehead_", {"bead", "rigid"}, 5);        // none
  labels.push_back({"LT", {"LT"}});
  labels.push_back({"upper_incisors", {"upper_incisors"}});
  const Eigen::Matrix3Xd positions = Eigen::Matrix3Xd::Zero(3, labels.size());
  const PointLightPoints classic =
      SelectPointLightPoints(labels, positions, {}, PointLightOptions::Layout::kClassic);
  EXPECT_EQ(classic.flesh.cols(), 8 + 9 + 4 + 10);
  EXPECT_EQ(classic.incisors.cols(), 2);
  const PointLightPoints dense =
      SelectPointLightPoints(labels, positions, {}, PointLightOptions::Layout::kPixel);
  EXPECT_EQ(dense.flesh.cols(), 16 + 12 + 17 + 14 + 76 + 5);
  EXPECT_THROW(SelectPointLightPoints(labels, Eigen::Matrix3Xd::Zero(3, 3), {},
                                      PointLightOptions::Layout::kPixel),
               core::InputError);
}

TEST_F(RendererTest, SetViewWithANewSizeRendersAtThatSize) {
  View v = SmallView();
  v.width = 32;
  v.height = 24;
  renderer_->SetView(v);
  // u0 = 15.5, v0 = 11.5: the quad x ∈ [−5, 5], y ∈ [−2.5, 2.5] covers u ∈ [5.5, 25.5],
  // v ∈ [6.5, 16.5]: 20 × 10 pixels.
  const core::Image image = renderer_->Gouraud(Quad(-5, 5, -2.5, 2.5, 0), Flat());
  EXPECT_EQ(image.width, 32);
  EXPECT_EQ(image.height, 24);
  EXPECT_EQ(CountWhite(image), 200);
  EXPECT_EQ(image.at(6, 7).r, 255);
  EXPECT_EQ(image.at(5, 7).r, 0);
}

TEST_F(RendererTest, BadInputsAreInputErrors) {
  RenderMesh bad = Quad(-10, 10, -5, 5, 0);
  bad.triangles.push_back({0, 1, 7});
  EXPECT_THROW(renderer_->Gouraud(bad), core::InputError);
  PointLightOptions options;
  options.dot_px = -1;
  EXPECT_THROW(renderer_->PointLight(Quad(-10, 10, -5, 5, 0), {}, options), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
