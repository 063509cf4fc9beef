// Tests of the texture space and its sampler (tracker/appearance/texture_space.h) on a
// hand-made planar mesh seen by a hand-computed camera, where every texel's value is a known
// pixel.

#include "tracker/appearance/texture_space.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"

namespace plavis::tracker {
namespace {

// The texture space and the sampler work in float (relative precision 6e-8): barycentric weights
// sum to 1 within 1e-6, and place a texel on a 10 mm square within 1e-5 mm. The test image's
// value is its pixel coordinate (up to 120): a nearest read gives an integer back (1e-4), a
// bilinear read the coordinate within 1e-3 (2e-3 through a turned, perspective pose), far above
// float's 8e-6 there and far below the 0.25 px steps these tests tell apart.
constexpr double kFloatWeightTolerance = 1e-6;
constexpr double kFloatPositionTolerance_mm = 1e-5;
constexpr double kNearestTolerance = 1e-4;
constexpr double kSampledTolerance = 1e-3;
constexpr double kPerspectiveTolerance = 2e-3;

/// A 10 × 10 mm square in the plane z = 0 (corners 0..3), facing +z, in two triangles; with
/// `front`, a 2 × 2 mm square at z = 5 over x, y ∈ [2, 4] (points 4..7).
struct Plane {
  ShapeModel model;
  FaceMesh mesh;
};
Plane MakePlane(bool front = false) {
  std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  FaceMesh mesh{{{0, 1, 2}, {0, 2, 3}}};
  if (front) {
    p.insert(p.end(), {{2, 2, 5}, {4, 2, 5}, {4, 4, 5}, {2, 4, 5}});
    mesh.triangles.push_back({4, 5, 6});
    mesh.triangles.push_back({4, 6, 7});
  }
  std::vector<ModelPoint> points;
  Eigen::VectorXd mean(3 * static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    points.push_back({"p" + std::to_string(i), {}});
    mean.segment<3>(3 * static_cast<Eigen::Index>(i)) = p[i];
  }
  return {ShapeModel(points, mean, Eigen::MatrixXd::Zero(mean.size(), 7), kParameterNames), mesh};
}

/// Camera at (0, 0, 100) looking down −z, R = diag(1, −1, −1), f = 100 px, principal point
/// (u0, v0): a point (x, y, 0) lands at u = u0 + x, v = v0 − y (P = K [R | −R C]).
Matrix34 Camera(double u0, double v0) {
  Eigen::Matrix3d k;
  k << 100, 0, u0, 0, 100, v0, 0, 0, 1;
  Matrix34 rt = Matrix34::Zero();
  rt.leftCols<3>() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  rt.col(3) = Eigen::Vector3d(0, 0, 100);
  return k * rt;
}

/// A 120 × 100 image whose pixel (u, v) is R = u, G = v, B = 7 (stored BGR).
cv::Mat Coordinates() {
  cv::Mat image(100, 120, CV_8UC3);
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 120; ++u)
      image.at<cv::Vec3b>(v, u) = {7, static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(u)};
  }
  return image;
}

TEST(TextureSpace, GridOfThePlane) {
  // 1 mm texels on [0, 10]²: x0 = 0, y0 = 10, 11 × 11 centres, all on the square (edges
  // included, the diagonal's texels in the first triangle).
  const Plane plane = MakePlane();
  const TextureSpace s = BuildTextureSpace(plane.model, plane.mesh);
  EXPECT_EQ(s.width, 11);
  EXPECT_EQ(s.height, 11);
  EXPECT_DOUBLE_EQ(s.x0, 0);
  EXPECT_DOUBLE_EQ(s.y0, 10);
  ASSERT_EQ(s.texel_count(), 121);
  for (int t = 0; t < s.texel_count(); ++t) {
    const float* w = &s.weights[3 * t];
    EXPECT_NEAR(w[0] + w[1] + w[2], 1, kFloatWeightTolerance);
    // The texel's point on the reference shape is its grid centre.
    const auto& tri = s.triangles[s.triangle[t]];
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) x += w[k] * plane.model.mean().segment<3>(3 * tri[k]);
    EXPECT_NEAR(x.x(), s.col[t], kFloatPositionTolerance_mm);
    EXPECT_NEAR(x.y(), 10 - s.row[t], kFloatPositionTolerance_mm);
  }
  TextureSpaceOptions half;
  half.texel_mm = 0.5;  // 21 × 21
  EXPECT_EQ(BuildTextureSpace(plane.model, plane.mesh, half).texel_count(), 441);
}

TEST(TextureSpace, FrontMostTriangleWins) {
  // The small square 5 mm in front covers the 3 × 3 texels x, y ∈ {2, 3, 4}.
  const Plane plane = MakePlane(true);
  const TextureSpace s = BuildTextureSpace(plane.model, plane.mesh);
  ASSERT_EQ(s.texel_count(), 121);
  int front = 0;
  for (int t = 0; t < s.texel_count(); ++t) {
    const bool on_front = s.triangles[s.triangle[t]][0] == 4;
    const bool inside = s.col[t] >= 2 && s.col[t] <= 4 && 10 - s.row[t] >= 2 && 10 - s.row[t] <= 4;
    EXPECT_EQ(on_front, inside) << s.col[t] << "," << s.row[t];
    front += on_front;
  }
  EXPECT_EQ(front, 9);
}

struct Sampled {
  std::vector<float> rgb;
  std::vector<std::uint8_t> mask;
  int support = 0;
};
Sampled Sample(const Plane& plane, const TextureSpace& s, TextureSampling mode, const Matrix34& p,
               const RigidMotion& pose) {
  TextureSampler sampler(s, mode);
  Sampled out{std::vector<float>(3 * s.texel_count()), std::vector<std::uint8_t>(s.texel_count())};
  out.support =
      sampler.SampleTexture(Coordinates(), plane.model.SynthesizePoints(Eigen::VectorXd::Zero(7)),
                            p, pose, out.rgb.data(), out.mask.data());
  return out;
}

TEST(TextureSampler, EachTexelReadsItsPixel) {
  // Texel (col, row) is the point (col, 10 − row, 0): pixel (50 + col, 60 − 10 + row), so its
  // colour is (50 + col, 50 + row, 7). A head translation (2, −3, 0) moves it to pixel
  // (52 + col, 53 + row).
  const Plane plane = MakePlane();
  const TextureSpace s = BuildTextureSpace(plane.model, plane.mesh);
  for (const auto mode : {TextureSampling::kNearest, TextureSampling::kBilinear}) {
    const Sampled a = Sample(plane, s, mode, Camera(50, 60), {});
    EXPECT_EQ(a.support, 121);
    RigidMotion moved;
    moved.t = Eigen::Vector3d(2, -3, 0);
    const Sampled b = Sample(plane, s, mode, Camera(50, 60), moved);
    for (int t = 0; t < s.texel_count(); ++t) {
      ASSERT_EQ(a.mask[t], 1);
      EXPECT_NEAR(a.rgb[3 * t], 50 + s.col[t], kSampledTolerance);
      EXPECT_NEAR(a.rgb[3 * t + 1], 50 + s.row[t], kSampledTolerance);
      EXPECT_NEAR(a.rgb[3 * t + 2], 7, kSampledTolerance);
      EXPECT_NEAR(b.rgb[3 * t], 52 + s.col[t], kSampledTolerance);
      EXPECT_NEAR(b.rgb[3 * t + 1], 53 + s.row[t], kSampledTolerance);
    }
  }
}

TEST(TextureSampler, NearestRoundsBilinearInterpolates) {
  // Principal point u0 = 50.25: the texel falls at u = 50.25 + col. Nearest reads pixel
  // 50 + col (R = 50 + col); bilinear blends 50 + col and 51 + col: R = 50.25 + col.
  const Plane plane = MakePlane();
  const TextureSpace s = BuildTextureSpace(plane.model, plane.mesh);
  const Sampled nearest = Sample(plane, s, TextureSampling::kNearest, Camera(50.25, 60), {});
  const Sampled bilinear = Sample(plane, s, TextureSampling::kBilinear, Camera(50.25, 60), {});
  for (int t = 0; t < s.texel_count(); ++t) {
    EXPECT_NEAR(nearest.rgb[3 * t], 50 + s.col[t], kNearestTolerance);
    EXPECT_NEAR(bilinear.rgb[3 * t], 50.25 + s.col[t], kSampledTolerance);
    EXPECT_NEAR(bilinear.rgb[3 * t + 1], 50 + s.row[t], kSampledTolerance);
  }
  // u0 = 50.75: nearest now reads 51 + col.
  const Sampled later = Sample(plane, s, TextureSampling::kNearest, Camera(50.75, 60), {});
  for (int t = 0; t < s.texel_count(); ++t)
    EXPECT_NEAR(later.rgb[3 * t], 51 + s.col[t], kNearestTolerance);
}

TEST(TextureSampler, SupportExcludesBackFacesAndOutsideTheImage) {
  const Plane plane = MakePlane();
  const TextureSpace s = BuildTextureSpace(plane.model, plane.mesh);
  // Turned by 180° about y, the square faces away from the camera: no texel.
  RigidMotion turned;
  turned.r = Eigen::Vector3d(0, std::numbers::pi, 0);
  EXPECT_EQ(Sample(plane, s, TextureSampling::kNearest, Camera(50, 60), turned).support, 0);
  // u0 = 115: u = 115 + col; the image's last column is 119, so col 0 … 4 (5 × 11 texels).
  for (const auto mode : {TextureSampling::kNearest, TextureSampling::kBilinear}) {
    const Sampled edge = Sample(plane, s, mode, Camera(115, 60), {});
    EXPECT_EQ(edge.support, 55);
    for (int t = 0; t < s.texel_count(); ++t) {
      EXPECT_EQ(edge.mask[t], s.col[t] <= 4 ? 1 : 0);
      if (!edge.mask[t]) {
        EXPECT_EQ(edge.rgb[3 * t], 0.f);
      }
    }
  }
}

TEST(TextureSampler, PerspectiveIsExact) {
  // The square turned 40° about y and pushed 30 mm away: each texel must read the pixel where
  // its 3D point projects (tracker::Project, eq. 1.5), on the linear image (bilinear: R = u,
  // G = v exactly).
  const Plane plane = MakePlane();
  const TextureSpace s = BuildTextureSpace(plane.model, plane.mesh);
  RigidMotion pose;
  pose.r = Eigen::Vector3d(0.1, 40 * std::numbers::pi / 180, 0);
  pose.t = Eigen::Vector3d(3, 2, -30);
  const Matrix34 p = Camera(50, 60);
  const Sampled got = Sample(plane, s, TextureSampling::kBilinear, p, pose);
  EXPECT_EQ(got.support, 121);
  for (int t = 0; t < s.texel_count(); ++t) {
    const Eigen::Vector3d x(s.col[t], 10 - s.row[t], 0);
    const auto uv = Project(p, pose.Apply(x));
    ASSERT_TRUE(uv);
    EXPECT_NEAR(got.rgb[3 * t], uv->x(), kPerspectiveTolerance);
    EXPECT_NEAR(got.rgb[3 * t + 1], uv->y(), kPerspectiveTolerance);
  }
}

TEST(TextureSampler, RejectsBadInput) {
  const Plane plane = MakePlane();
  const TextureSpace s = BuildTextureSpace(plane.model, plane.mesh);
  TextureSampler sampler(s, TextureSampling::kNearest);
  std::vector<float> rgb(3 * 121);
  std::vector<std::uint8_t> mask(121);
  EXPECT_THROW(sampler.SampleTexture(cv::Mat(10, 10, CV_8UC1), plane.model.mean().reshaped(3, 4),
                                     Camera(50, 60), {}, rgb.data(), mask.data()),
               core::InputError);
  EXPECT_THROW(sampler.SampleTexture(Coordinates(), Eigen::Matrix3Xd::Zero(3, 3), Camera(50, 60),
                                     {}, rgb.data(), mask.data()),
               core::InputError);
  EXPECT_THROW(ParseTextureSampling("cubic", "--texture-sampling"), core::InputError);
  TextureSpaceOptions bad;
  bad.texel_mm = 0;
  EXPECT_THROW(BuildTextureSpace(plane.model, plane.mesh, bad), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
