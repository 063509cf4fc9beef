// The tracker's cost ε(p) (eq. 3.5-3.10) on hand-made models, cameras and images whose every
// value is computed by hand in the comments.
#include "tracker/track/frame_cost.h"
#include "tracker/track/texture_residual.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "core/error.h"

namespace plavis::tracker {
namespace {

// ε over 16 float descriptor entries (24-bit mantissa) of up to 8, with the hand sums' decimals.
constexpr double kFloatDescriptorSums = 1e-5;
// A zero ε, or one over floats near 1: the float rounding of the planes and textures.
constexpr double kFloatDescriptors = 1e-6;

/// A camera at the world origin looking along +z: u = (100 x + 50 z) / z, v = (100 y + 40 z) / z.
Matrix34 HandCamera() {
  Matrix34 P;
  P << 100, 0, 50, 0, 0, 100, 40, 0, 0, 0, 1, 0;
  return P;
}

TEST(ParameterLayout, PacksAlphaThenTranslationThenRotation) {
  const ParameterLayout with{2, true}, without{2, false};
  EXPECT_EQ(with.size(), 8);
  EXPECT_EQ(without.size(), 2);
  RigidMotion pose;
  pose.t = {1, 2, 3};
  pose.r = {0.1, 0.2, 0.3};
  const Eigen::VectorXd p = with.Pack(Eigen::Vector2d(5, 6), pose);
  ASSERT_EQ(p.size(), 8);
  EXPECT_EQ(p[0], 5);
  EXPECT_EQ(p[2], 1);
  EXPECT_EQ(p[7], 0.3);
  const RigidMotion back = with.Pose(p.data(), RigidMotion{});
  EXPECT_EQ(back.t, pose.t);
  EXPECT_EQ(back.r, pose.r);
  // Without the pose in p, the fixed one is returned.
  EXPECT_EQ(without.Pose(p.data(), pose).t, pose.t);
}

TEST(ProjectPoints, ProjectsThePosedPointsAndFlagsPointsBehind) {
  // Skull (1, 2, 0) moved by t = (0, 0, 10): world (1, 2, 10) → u = (100 + 500) / 10 = 60,
  // v = (200 + 400) / 10 = 60.
  Eigen::Matrix3Xd x(3, 2);
  x << 1, 0, 2, 0, 0, -20;
  RigidMotion pose;
  pose.t = {0, 0, 10};
  float uv[4];
  EXPECT_FALSE(ProjectPoints(HandCamera(), pose, x, uv));  // the second is at z = −10
  EXPECT_FLOAT_EQ(uv[0], 60);
  EXPECT_FLOAT_EQ(uv[1], 60);
  EXPECT_TRUE(std::isnan(uv[2]));
  x(2, 1) = 5;  // now at z = 15: u = 50, v = 40
  EXPECT_TRUE(ProjectPoints(HandCamera(), pose, x, uv));
  EXPECT_FLOAT_EQ(uv[2], 50);
  EXPECT_FLOAT_EQ(uv[3], 40);
}

/// Two points at z = 10 in the skull frame (identity pose), one parameter moving the first
/// point's x by 1 mm per σ: point 0 projects to u = 50 + 10 α, v = 40; point 1 to (60, 40).
ShapeModel TwoPointModel() {
  std::vector<ModelPoint> points = {{"a", {"bead"}}, {"b", {"bead"}}};
  Eigen::VectorXd mean(6);
  mean << 0, 0, 10, 1, 0, 10;
  Eigen::MatrixXd modes = Eigen::MatrixXd::Zero(6, 1);
  modes(0, 0) = 1;
  return ShapeModel(points, mean, modes, {"p"});
}

TEST(LocalAppearanceCost, IsTheNormOfTheDescriptorDifferenceOverItsSizePlusThePenalty) {
  const ShapeModel shape = TwoPointModel();
  LocalAppearanceModel model;
  model.kind = AppearanceKind::kLaLin;
  model.parameters = {"p"};
  model.points = {0, 1};
  model.point_names = {"a", "b"};
  model.la0 = Eigen::VectorXf::Zero(16);
  model.mla = Eigen::MatrixXf::Zero(16, 1);
  // Plane c holds c + 0.01 u (linear in u, so bilinear sampling is exact).
  DescriptorPlanes planes;
  planes.roi = cv::Rect(0, 0, 100, 100);
  for (int c = 0; c < kDescriptorSize; ++c) {
    planes.planes[c] = cv::Mat(100, 100, CV_32F);
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 100; ++x) planes.planes[c].at<float>(y, x) = c + 0.01f * x;
  }
  LocalAppearanceCost cost(shape, model, HandCamera(), ParameterLayout{1, false});
  cost.SetFrame(&planes);
  EXPECT_EQ(cost.residual_size(), 16);
  // α = 0: e = (c + 0.5) for point 0 and (c + 0.6) for point 1, c = 0 … 7.
  // Σ (c + 0.5)² = 140 + 28 + 2 = 170; Σ (c + 0.6)² = 140 + 33.6 + 2.88 = 176.48;
  // ε = sqrt(346.48) / 16 (eq. 3.9), no penalty below γ = 3.
  double p = 0;
  EXPECT_NEAR(cost(&p), std::sqrt(346.48) / 16, kFloatDescriptorSums);
  // α = 4: point 0 at u = 90, e = c + 0.9: Σ = 140 + 50.4 + 6.48 = 196.88; ρ(4) = 0.2 (e − 1).
  p = 4;
  EXPECT_NEAR(cost(&p), std::sqrt(196.88 + 176.48) / 16 + 0.2 * (std::exp(1.0) - 1),
              kFloatDescriptorSums);
  // The model's prediction is subtracted (eq. 3.8): LA0 = the descriptors at α = 0 → ε = 0.
  for (int c = 0; c < 8; ++c) {
    model.la0[c] = c + 0.5f;
    model.la0[8 + c] = c + 0.6f;
  }
  LocalAppearanceCost exact(shape, model, HandCamera(), ParameterLayout{1, false});
  exact.SetFrame(&planes);
  p = 0;
  EXPECT_NEAR(exact(&p), 0, kFloatDescriptors);
  // M_LA follows point 0's move: 0.1 per σ on every component → ε = 0 at α = 2 too.
  for (int c = 0; c < 8; ++c) model.mla(c, 0) = 0.1f;
  LocalAppearanceCost linear(shape, model, HandCamera(), ParameterLayout{1, false});
  linear.SetFrame(&planes);
  p = 2;
  EXPECT_NEAR(linear(&p), 0, kFloatDescriptorSums);
}

/// A 10 mm square in the skull plane z = 0, its normal +z, seen from a camera 50 mm in front
/// of it: the pose turns it by π about y (normal −z, towards the camera at the origin) and
/// moves it to z = 50.
struct Square {
  ShapeModel shape = [] {
    std::vector<ModelPoint> points = {{"a", {}}, {"b", {}}, {"c", {}}, {"d", {}}};
    Eigen::VectorXd mean(12);
    mean << 0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 10, 0;
    return ShapeModel(points, mean, Eigen::MatrixXd::Zero(12, 1), {"p"});
  }();
  FaceMesh mesh{{{0, 1, 2}, {0, 2, 3}}};
  RigidMotion pose = [] {
    RigidMotion m;
    m.t = {5, 5, 50};
    m.r = {0, M_PI, 0};
    return m;
  }();
};

/// A tex_cst model over the square's 1 mm texels, every texel modelled, T0 left to the test.
TextureModel SquareTexCst(const Square& sq) {
  TextureModel model;
  model.kind = AppearanceKind::kTexCst;
  model.parameters = {"p"};
  model.space = BuildTextureSpace(sq.shape, sq.mesh);
  const int m = model.space.texel_count();
  model.valid.assign(m, 1);
  model.t0.resize(3 * m);
  model.mt.resize(3 * m, 0);
  return model;
}

TEST(TextureCost, ComparesIntensityNormalisedColoursOverTheModelledSupport) {
  Square sq;
  TextureModel model = SquareTexCst(sq);
  const int m = model.space.texel_count();
  ASSERT_GT(m, 50);  // 1 mm texels over 100 mm²
  // The analysed image: (B, G, R) = (180, 120, 60) everywhere, so RGB / L = (0.5, 1, 1.5).
  const cv::Mat image(120, 160, CV_8UC3, cv::Scalar(180, 120, 60));
  // T0 = (30, 60, 90) per texel: the same normalised colour → e = 0.
  for (int t = 0; t < m; ++t) model.t0.segment<3>(3 * t) = Eigen::Vector3f(30, 60, 90);
  {
    TextureCost cost(sq.shape, model, HandCamera(), ParameterLayout{1, false},
                     TextureSampling::kNearest);
    cost.SetFrame(&image);
    cost.SetFixedPose(sq.pose);
    const double p = 0;
    EXPECT_NEAR(cost(&p), 0, kFloatDescriptors);
    EXPECT_EQ(cost.residual_size(), 3 * m);  // every texel faces the camera and is in view
  }
  // T0 = (90, 60, 30): normalised (1.5, 1, 0.5), e = (−1, 0, 1) per texel: ‖e‖² = 2 m over
  // N_e = 3 m; with half the texels not modelled, m/2 of them.
  for (int t = 0; t < m; ++t) model.t0.segment<3>(3 * t) = Eigen::Vector3f(90, 60, 30);
  for (int t = 0; t < m; t += 2) model.valid[t] = 0;
  const int kept = m / 2;
  TextureCost cost(sq.shape, model, HandCamera(), ParameterLayout{1, false},
                   TextureSampling::kNearest);
  cost.SetFrame(&image);
  cost.SetFixedPose(sq.pose);
  const double p = 0;
  EXPECT_NEAR(cost(&p), std::sqrt(2.0 * kept) / (3.0 * kept), kFloatDescriptors);
  EXPECT_EQ(cost.residual_size(), 3 * kept);
  // Seen from behind (no turn), no texel faces the camera: ε = +∞.
  RigidMotion behind = sq.pose;
  behind.r = {0, 0, 0};
  cost.SetFixedPose(behind);
  EXPECT_TRUE(std::isinf(cost(&p)));
}

// The thesis divides each texel by its own intensity, which divides a shadow out; kFace
// divides every texel by one mean intensity, which keeps it and still cancels a global gain.
TEST(TextureCost, FaceNormalisationDividesByOneMeanIntensityAndKeepsTheShading) {
  Square sq;
  TextureModel model = SquareTexCst(sq);
  const int m = model.space.texel_count();
  // The model: every other texel in a shadow at half the intensity, (R, G, B) = (30, 60, 90)
  // lit, (15, 30, 45) shaded; the image uniformly lit, RGB (60, 120, 180) (BGR 180, 120, 60).
  int lit = 0;
  for (int t = 0; t < m; ++t) {
    const bool shaded = t % 2 == 1;
    model.t0.segment<3>(3 * t) = shaded ? Eigen::Vector3f(15, 30, 45) : Eigen::Vector3f(30, 60, 90);
    lit += !shaded;
  }
  const int shaded = m - lit;
  const cv::Mat image(120, 160, CV_8UC3, cv::Scalar(180, 120, 60));
  const double p = 0;
  auto epsilon = [&](const cv::Mat& frame, TextureNormalisation normalisation) {
    TextureCost cost(sq.shape, model, HandCamera(), ParameterLayout{1, false},
                     TextureSampling::kNearest, PenaltyOptions{}, normalisation);
    cost.SetFrame(&frame);
    cost.SetFixedPose(sq.pose);
    const double e = cost(&p);
    EXPECT_EQ(cost.residual_size(), 3 * m);
    return e;
  };
  // Per texel: both normalise to (0.5, 1, 1.5) everywhere, the shadow is invisible.
  EXPECT_NEAR(epsilon(image, TextureNormalisation::kTexel), 0, kFloatDescriptors);
  // One mean: L̄_a = 120; L̄_s = (60 lit + 30 shaded) / m. The image normalises to
  // (0.5, 1, 1.5); a lit texel of the model to (30, 60, 90) / L̄_s, a shaded one to half that.
  const double mean_s = (60.0 * lit + 30.0 * shaded) / m;
  const double image_rgb[3] = {0.5, 1.0, 1.5}, lit_rgb[3] = {30, 60, 90};
  double squared = 0;
  for (int c = 0; c < 3; ++c) {
    squared += lit * std::pow(image_rgb[c] - lit_rgb[c] / mean_s, 2) +
               shaded * std::pow(image_rgb[c] - 0.5 * lit_rgb[c] / mean_s, 2);
  }
  const double expected = std::sqrt(squared) / (3.0 * m);  // ε = ‖e‖ / N_e (eq. 3.9), K = 0
  // With m even, L̄_s = 45: e = ∓(1/6, 1/3, 1/2) on every texel, ‖e‖² = 7/18 each.
  if (m % 2 == 0) {
    EXPECT_NEAR(squared, 7.0 * m / 18, 1e-9 * m);
  }
  EXPECT_GT(expected, 0.01);
  EXPECT_NEAR(epsilon(image, TextureNormalisation::kFace), expected, kFloatDescriptors);
  // A global gain (the image at half its intensity) changes neither.
  const cv::Mat darker(120, 160, CV_8UC3, cv::Scalar(90, 60, 30));
  EXPECT_NEAR(epsilon(darker, TextureNormalisation::kFace), expected, kFloatDescriptors);
  EXPECT_NEAR(epsilon(darker, TextureNormalisation::kTexel), 0, kFloatDescriptors);
}

TEST(TextureNormalisation, NamesAndParses) {
  EXPECT_STREQ(TextureNormalisationName(TextureNormalisation::kTexel), "texel");
  EXPECT_STREQ(TextureNormalisationName(TextureNormalisation::kFace), "face");
  EXPECT_EQ(ParseTextureNormalisation("face", "--texture-normalisation"),
            TextureNormalisation::kFace);
  EXPECT_EQ(ParseTextureNormalisation("texel", "--texture-normalisation"),
            TextureNormalisation::kTexel);
  try {
    ParseTextureNormalisation("global", "--texture-normalisation");
    FAIL() << "no exception";
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "--texture-normalisation: 'global', expected texel or face");
  }
}

/// ε computed the long way, in double: the image warped by TextureSampler::SampleTexture, T(α)
/// by TextureModel::Predict, then eq. 3.4 and 3.9 written out in double precision.
double TextureCostTheLongWay(const Square& sq, const TextureModel& model, const cv::Mat& image,
                             TextureSampling sampling, double alpha, std::int64_t* size) {
  const int m = model.space.texel_count();
  TextureSampler sampler(model.space, sampling);
  std::vector<float> rgb(3 * m), predicted(3 * m);
  std::vector<std::uint8_t> mask(m);
  sampler.SampleTexture(image, sq.shape.SynthesizePoints(Eigen::VectorXd::Constant(1, alpha)),
                        HandCamera(), sq.pose, rgb.data(), mask.data());
  model.Predict(Eigen::VectorXd::Constant(1, alpha), predicted.data());
  double squared = 0;
  std::int64_t count = 0;
  for (int t = 0; t < m; ++t) {
    if (!mask[t] || !model.valid[t]) continue;
    const double la = (rgb[3 * t] + rgb[3 * t + 1] + rgb[3 * t + 2]) / 3.0;
    const double ls = (predicted[3 * t] + predicted[3 * t + 1] + predicted[3 * t + 2]) / 3.0;
    for (int c = 0; c < 3; ++c) {
      const double e = rgb[3 * t + c] / la - predicted[3 * t + c] / ls;
      squared += e * e;
    }
    count += 3;
  }
  *size = count;
  // ε = ‖e‖ / N_e + K(α), K = λ (exp(max(0, |α| − γ)) − 1) summed: α = 0.7 < γ, K = 0.
  return std::sqrt(squared) / static_cast<double>(count);
}

TEST(TextureCost, EqualsTheWarpThenThePredictionThenTheResidual) {
  Square sq;
  TextureModel model;
  model.kind = AppearanceKind::kTexLin;
  model.parameters = {"p"};
  model.space = BuildTextureSpace(sq.shape, sq.mesh);
  const int m = model.space.texel_count();
  model.valid.assign(m, 1);
  for (int t = 0; t < m; t += 3) model.valid[t] = 0;
  model.t0.resize(3 * m);
  model.mt.resize(3 * m, 1);
  for (int t = 0; t < m; ++t) {
    model.t0.segment<3>(3 * t) = Eigen::Vector3f(40 + t % 7, 80, 120 - t % 5);
    model.mt.block<3, 1>(3 * t, 0) = Eigen::Vector3f(3, -2, 1 + t % 3);
  }
  // A gradient, so that nearest and bilinear differ: (B, G, R) = (2 x, 3 y, 200 − x).
  cv::Mat image(120, 160, CV_8UC3);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<std::uint8_t>(2 * x % 256), static_cast<std::uint8_t>(3 * y % 256),
                    static_cast<std::uint8_t>(200 - x));
  for (const TextureSampling sampling : {TextureSampling::kNearest, TextureSampling::kBilinear}) {
    TextureCost cost(sq.shape, model, HandCamera(), ParameterLayout{1, false}, sampling);
    cost.SetFrame(&image);
    cost.SetFixedPose(sq.pose);
    const double alpha = 0.7;
    std::int64_t size = 0;
    const double expected = TextureCostTheLongWay(sq, model, image, sampling, alpha, &size);
    EXPECT_GT(expected, 1e-3);  // not a vacuous match
    EXPECT_NEAR(cost(&alpha), expected, 1e-6 * expected) << TextureSamplingName(sampling);
    EXPECT_EQ(cost.residual_size(), size);
    EXPECT_EQ(size, 3 * (m - (m + 2) / 3));  // every modelled texel is in view
  }
}

/// A tex_lin model of three modes on 0.25 mm texels of the square (1 600 texels: seven blocks of
/// TextureResidual, two runs of its float sums), with every case of the residual: texels not
/// modelled, texels whose T(α) is black (L_s = 0), an image with black pixels (L_a = 0) and too
/// short for the square's last rows (texels outside the support).
struct ResidualCase {
  Square sq;
  TextureModel model;
  cv::Mat image;
  ResidualCase() {
    model.kind = AppearanceKind::kTexLin;
    model.parameters = {"p"};
    TextureSpaceOptions fine;
    fine.texel_mm = 0.25;
    model.space = BuildTextureSpace(sq.shape, sq.mesh, fine);
    const int m = model.space.texel_count();
    model.valid.assign(m, 1);
    model.t0.resize(3 * m);
    model.mt.resize(3 * m, 3);
    for (int t = 0; t < m; ++t) {
      model.valid[t] = t % 11 != 0;
      const bool black = t % 13 == 0;  // T0 = 0 and M_T = 0: L_s = 0 at any α
      model.t0.segment<3>(3 * t) =
          black ? Eigen::Vector3f::Zero() : Eigen::Vector3f(40 + t % 7, 80 + t % 3, 120 - t % 5);
      for (int k = 0; k < 3; ++k) {
        model.mt.block<3, 1>(3 * t, k) =
            black ? Eigen::Vector3f::Zero()
                  : Eigen::Vector3f(3 - k, -2 + 0.5f * (t % 4), 1 + (t + k) % 3);
      }
    }
    // The square spans v = 50 … 70 (Square's comment): 66 rows leave its last rows outside.
    image.create(66, 160, CV_8UC3);
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const bool black = (x + y) % 9 == 0;
        image.at<cv::Vec3b>(y, x) = black ? cv::Vec3b(0, 0, 0)
                                          : cv::Vec3b(static_cast<std::uint8_t>(2 * x % 256),
                                                      static_cast<std::uint8_t>(3 * y % 256),
                                                      static_cast<std::uint8_t>(200 - x));
      }
    }
  }
};

TEST(TextureResidual, EqualsTheStraightforwardSumAndTheResidualLoopItReplacedExactly) {
  ResidualCase c;
  const int m = c.model.space.texel_count();
  ASSERT_GT(m, 4 * TextureResidual::kBlockTexels + TextureResidual::kSumTexels / 2);
  const double alpha[3] = {0.7, -1.3, 2.1};
  const Eigen::Vector3d alpha_v(alpha[0], alpha[1], alpha[2]);
  // What it replaced: the warp (SampleTexture), T(α) (Predict), then the residual loop as it
  // was written (frame_cost.cc before TextureResidual): float squares in texel order, added in
  // double every 1 024 texels.
  TextureSampler sampler(c.model.space, TextureSampling::kNearest);
  std::vector<float> a(3 * m), s(3 * m);
  std::vector<std::uint8_t> mask(m);
  const Eigen::Matrix3Xd points = c.sq.shape.SynthesizePoints(Eigen::VectorXd::Constant(1, 0.4));
  sampler.SampleTexture(c.image, points, HandCamera(), c.sq.pose, a.data(), mask.data());
  c.model.Predict(alpha_v, s.data());
  double old_sum = 0, direct = 0;
  std::int64_t old_texels = 0, black_a = 0, black_s = 0, outside = 0;
  for (int begin = 0; begin < m; begin += 1024) {
    float block = 0;
    for (int t = begin; t < std::min(m, begin + 1024); ++t) {
      const float w = static_cast<float>(mask[t] & c.model.valid[t]);
      const float la = a[3 * t] + a[3 * t + 1] + a[3 * t + 2];
      const float ls = s[3 * t] + s[3 * t + 1] + s[3 * t + 2];
      const float ka = la > 0 ? 3.0f / la : 0.0f;
      const float ks = ls > 0 ? 3.0f / ls : 0.0f;
      const float e0 = a[3 * t] * ka - s[3 * t] * ks;
      const float e1 = a[3 * t + 1] * ka - s[3 * t + 1] * ks;
      const float e2 = a[3 * t + 2] * ka - s[3 * t + 2] * ks;
      block += w * (e0 * e0 + e1 * e1 + e2 * e2);
      old_texels += mask[t] & c.model.valid[t];
    }
    old_sum += block;
  }
  // The straightforward formula, in double: Σ over modelled texels of the support of
  // Σ_c (a_c / L_a − s_c / L_s)², L = (R + G + B) / 3, a black colour left at 0.
  for (int t = 0; t < m; ++t) {
    outside += !mask[t];
    if (!mask[t] || !c.model.valid[t]) continue;
    const double la = (double{a[3 * t]} + a[3 * t + 1] + a[3 * t + 2]) / 3;
    const double ls = (double{s[3 * t]} + s[3 * t + 1] + s[3 * t + 2]) / 3;
    black_a += la == 0, black_s += ls == 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double e = (la > 0 ? a[3 * t + ch] / la : 0) - (ls > 0 ? s[3 * t + ch] / ls : 0);
      direct += e * e;
    }
  }
  // Every case is present.
  EXPECT_GT(outside, 100);
  EXPECT_GT(black_a, 10);
  EXPECT_GT(black_s, 10);
  EXPECT_GT(direct, 1.0);

  TextureResidual residual(c.model, TextureSampling::kNearest);
  residual.SetImage(c.image);
  TextureSampler projected(c.model.space, TextureSampling::kNearest);
  projected.ProjectTexels(points, HandCamera(), c.sq.pose);
  const TextureResidual::Sum sum = residual.Accumulate(projected, alpha);
  EXPECT_EQ(sum.texels, old_texels);
  EXPECT_EQ(sum.squared, old_sum);  // the same arithmetic in the same order: bit for bit
  EXPECT_NEAR(sum.squared, direct, 1e-6 * direct);
}

TEST(TextureResidual, BilinearEqualsTheStraightforwardSum) {
  ResidualCase c;
  const int m = c.model.space.texel_count();
  const double alpha[3] = {-0.2, 0.9, 3.5};
  TextureSampler sampler(c.model.space, TextureSampling::kBilinear);
  std::vector<float> a(3 * m), s(3 * m);
  std::vector<std::uint8_t> mask(m);
  const Eigen::Matrix3Xd points = c.sq.shape.SynthesizePoints(Eigen::VectorXd::Constant(1, -0.3));
  sampler.SampleTexture(c.image, points, HandCamera(), c.sq.pose, a.data(), mask.data());
  c.model.Predict(Eigen::Vector3d(alpha[0], alpha[1], alpha[2]), s.data());
  double direct = 0;
  std::int64_t texels = 0;
  for (int t = 0; t < m; ++t) {
    if (!mask[t] || !c.model.valid[t]) continue;
    const double la = (double{a[3 * t]} + a[3 * t + 1] + a[3 * t + 2]) / 3;
    const double ls = (double{s[3 * t]} + s[3 * t + 1] + s[3 * t + 2]) / 3;
    for (int ch = 0; ch < 3; ++ch) {
      const double e = (la > 0 ? a[3 * t + ch] / la : 0) - (ls > 0 ? s[3 * t + ch] / ls : 0);
      direct += e * e;
    }
    ++texels;
  }
  TextureResidual residual(c.model, TextureSampling::kBilinear);
  residual.SetImage(c.image);
  sampler.ProjectTexels(points, HandCamera(), c.sq.pose);
  const TextureResidual::Sum sum = residual.Accumulate(sampler, alpha);
  EXPECT_EQ(sum.texels, texels);
  EXPECT_GT(direct, 1.0);
  EXPECT_NEAR(sum.squared, direct, 1e-6 * direct);
}

// kFace over several blocks, with texels outside the support, unmodelled ones and black
// pixels and colours, either sampling: Σ over the modelled texels of the support of
// Σ_c (a_c / L̄_a − s_c / L̄_s)², L̄ the mean of (R + G + B) / 3 over those texels, in double.
TEST(TextureResidual, FaceNormalisationEqualsTheStraightforwardSum) {
  ResidualCase c;
  const int m = c.model.space.texel_count();
  ASSERT_GT(m, 4 * TextureResidual::kBlockTexels);
  const double alpha[3] = {0.3, -1.7, 1.2};
  for (const TextureSampling sampling : {TextureSampling::kNearest, TextureSampling::kBilinear}) {
    SCOPED_TRACE(TextureSamplingName(sampling));
    TextureSampler sampler(c.model.space, sampling);
    std::vector<float> a(3 * m), s(3 * m);
    std::vector<std::uint8_t> mask(m);
    const Eigen::Matrix3Xd points = c.sq.shape.SynthesizePoints(Eigen::VectorXd::Constant(1, 0.2));
    sampler.SampleTexture(c.image, points, HandCamera(), c.sq.pose, a.data(), mask.data());
    c.model.Predict(Eigen::Vector3d(alpha[0], alpha[1], alpha[2]), s.data());
    double la = 0, ls = 0;
    std::int64_t texels = 0, black_a = 0;
    for (int t = 0; t < m; ++t) {
      if (!mask[t] || !c.model.valid[t]) continue;
      la += double{a[3 * t]} + a[3 * t + 1] + a[3 * t + 2];
      ls += double{s[3 * t]} + s[3 * t + 1] + s[3 * t + 2];
      black_a += a[3 * t] + a[3 * t + 1] + a[3 * t + 2] == 0;
      ++texels;
    }
    la /= 3.0 * texels, ls /= 3.0 * texels;
    double direct = 0;
    for (int t = 0; t < m; ++t) {
      if (!mask[t] || !c.model.valid[t]) continue;
      for (int ch = 0; ch < 3; ++ch) direct += std::pow(a[3 * t + ch] / la - s[3 * t + ch] / ls, 2);
    }
    EXPECT_GT(texels, m / 3);
    EXPECT_LT(texels, m - 100);
    if (sampling == TextureSampling::kNearest) {
      EXPECT_GT(black_a, 10);
    }
    EXPECT_GT(direct, 1.0);
    TextureResidual residual(c.model, sampling, TextureNormalisation::kFace);
    residual.SetImage(c.image);
    sampler.ProjectTexels(points, HandCamera(), c.sq.pose);
    const TextureResidual::Sum sum = residual.Accumulate(sampler, alpha);
    EXPECT_EQ(sum.texels, texels);
    EXPECT_NEAR(sum.squared, direct, 1e-5 * direct);
    // It differs from the thesis's per-texel normalisation on this case.
    TextureResidual thesis(c.model, sampling);
    thesis.SetImage(c.image);
    EXPECT_GT(std::abs(thesis.Accumulate(sampler, alpha).squared - sum.squared), 0.1 * direct);
  }
}

/// The bilinear read as TextureResidual did it before it was vectorised (GatherBilinear, a
/// scalar loop over image.data with image.step), after the support test of NearestOffsets:
/// the B, G, R → R, G, B colour of a texel projected at (u, v) of depth sign z, and whether it
/// is in the support (the colour is then 0).
bool OldBilinear(const cv::Mat& image, float u_of, float v_of, float z, float* rgb_out) {
  const int w = image.cols, h = image.rows;
  const bool inside = z > 0 && u_of >= -0.5f && u_of < w - 0.5f && v_of >= -0.5f && v_of < h - 0.5f;
  rgb_out[0] = rgb_out[1] = rgb_out[2] = 0.f;
  if (!inside) return false;
  const float u_max = static_cast<float>(w - 1), v_max = static_cast<float>(h - 1);
  const std::size_t step = image.step;
  const float u = std::min(std::max(u_of, 0.f), u_max);
  const float v = std::min(std::max(v_of, 0.f), v_max);
  const int u0 = static_cast<int>(u), v0 = static_cast<int>(v);
  const int du = u0 + 1 < w ? 3 : 0;
  const std::size_t dv = v0 + 1 < h ? step : 0;
  const float au = u - u0, av = v - v0;
  const float w00 = (1 - au) * (1 - av), w01 = au * (1 - av), w10 = (1 - au) * av, w11 = au * av;
  const std::uint8_t* p = image.data + v0 * step + 3 * u0;
  float rgb[3];
  for (int c = 0; c < 3; ++c)
    rgb[2 - c] = w00 * p[c] + w01 * p[du + c] + w10 * p[dv + c] + w11 * p[dv + du + c];
  std::copy_n(rgb, 3, rgb_out);
  return true;
}

/// ‖e_t‖² of one texel as the residual loop wrote it (frame_cost.cc before TextureResidual).
float OldSquare(const float* a, const float* s) {
  const float la = a[0] + a[1] + a[2];
  const float ls = s[0] + s[1] + s[2];
  const float ka = la > 0 ? 3.0f / la : 0.0f;
  const float ks = ls > 0 ? 3.0f / ls : 0.0f;
  const float e0 = a[0] * ka - s[0] * ks;
  const float e1 = a[1] * ka - s[1] * ks;
  const float e2 = a[2] * ka - s[2] * ks;
  return e0 * e0 + e1 * e1 + e2 * e2;
}

TEST(TextureResidual, BilinearEqualsTheScalarGatherItReplacedExactly) {
  ResidualCase c;
  const int m = c.model.space.texel_count();
  const int w = c.image.cols, h = c.image.rows;
  // Projections anywhere, and on every border case: at 0 and −0, half a pixel out (the last
  // float inside and the first outside), at w − 1 and h − 1 (no right / lower neighbour),
  // between w − 1 and w − 0.5 (clamped), beyond, NaN and ±∞; depths ≤ 0 and NaN.
  const auto borders = [](int n) {
    const float inf = std::numeric_limits<float>::infinity();
    const float last = static_cast<float>(n - 1), end = n - 0.5f;
    return std::vector<float>{-2.f,         std::nextafter(-0.5f, -inf),
                              -0.5f,        -0.25f,
                              -0.f,         0.f,
                              0.5f,         1.f,
                              last - 0.5f,  std::nextafter(last, -inf),
                              last,         std::nextafter(last, inf),
                              last + 0.25f, std::nextafter(end, -inf),
                              end,          static_cast<float>(n),
                              n + 7.5f,     std::numeric_limits<float>::quiet_NaN(),
                              inf,          -inf};
  };
  const std::vector<float> u_border = borders(w), v_border = borders(h);
  const std::vector<float> z_bad = {0.f, -0.f, -1.f, std::numeric_limits<float>::quiet_NaN()};
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<float> u_any(-1.f, w + 0.f), v_any(-1.f, h + 0.f);
  std::uniform_int_distribution<std::size_t> u_pick(0, u_border.size() - 1),
      v_pick(0, v_border.size() - 1), z_pick(0, z_bad.size() - 1);
  std::vector<float> u(m), v(m), z(m);
  for (int t = 0; t < m; ++t) {
    u[t] = t % 4 == 0 || t % 4 == 2 ? u_border[u_pick(rng)] : u_any(rng);
    v[t] = t % 4 == 1 || t % 4 == 2 ? v_border[v_pick(rng)] : v_any(rng);
    z[t] = t % 7 == 3 ? z_bad[z_pick(rng)] : 0.5f + t % 5;
  }
  const double alpha[3] = {1.1, -0.6, 2.7};
  std::vector<float> s(3 * m), a(3 * m);
  c.model.Predict(Eigen::Vector3d(alpha[0], alpha[1], alpha[2]), s.data());
  // The old gather, then the residual loop: float squares in texel order, added in double
  // every 1 024 texels.
  std::vector<float> square(m, 0.f);
  std::vector<std::uint8_t> in(m);
  double old_sum = 0;
  std::int64_t old_texels = 0;
  int at_last_u = 0, at_last_v = 0, clamped = 0, bad_z = 0, nan_u = 0;
  for (int begin = 0; begin < m; begin += 1024) {
    float run = 0;
    for (int t = begin; t < std::min(m, begin + 1024); ++t) {
      in[t] = OldBilinear(c.image, u[t], v[t], z[t], &a[3 * t]) && c.model.valid[t];
      square[t] = static_cast<float>(in[t]) * OldSquare(&a[3 * t], &s[3 * t]);
      run += square[t];
      old_texels += in[t];
      at_last_u += in[t] && u[t] == w - 1, at_last_v += in[t] && v[t] == h - 1;
      clamped += in[t] && (u[t] > w - 1 || v[t] > h - 1 || u[t] < 0 || v[t] < 0);
      bad_z += !(z[t] > 0), nan_u += std::isnan(u[t]);
    }
    old_sum += run;
  }
  // Every case is present.
  EXPECT_GT(old_texels, m / 3);
  EXPECT_LT(old_texels, m - 200);
  EXPECT_GT(at_last_u, 5);
  EXPECT_GT(at_last_v, 5);
  EXPECT_GT(clamped, 50);
  EXPECT_GT(bad_z, 100);
  EXPECT_GT(nan_u, 10);
  EXPECT_GT(old_sum, 1.0);

  TextureResidual residual(c.model, TextureSampling::kBilinear);
  residual.SetImage(c.image);
  const TextureResidual::Sum sum = residual.Accumulate(u.data(), v.data(), z.data(), alpha);
  EXPECT_EQ(sum.texels, old_texels);
  EXPECT_EQ(sum.squared, old_sum);  // the same arithmetic in the same order: bit for bit
  // Texel by texel (a sum of one, so that no last bit is lost in the sum): every other texel
  // put behind the camera.
  std::vector<float> behind(m, -1.f);
  int differ = 0, first = -1;
  for (int t = 0; t < m; ++t) {
    if (!in[t]) continue;
    behind[t] = z[t];
    const TextureResidual::Sum one = residual.Accumulate(u.data(), v.data(), behind.data(), alpha);
    behind[t] = -1.f;
    if (one.texels != 1 || one.squared != double{square[t]})
      ++differ, first = first < 0 ? t : first;
  }
  EXPECT_EQ(differ, 0) << "first at texel " << first << ", u " << u[std::max(first, 0)] << ", v "
                       << v[std::max(first, 0)];
}

TEST(TextureResidual, RefusesAnImageThatIsNotBgr) {
  ResidualCase c;
  TextureResidual residual(c.model, TextureSampling::kNearest);
  EXPECT_THROW(residual.SetImage(cv::Mat(10, 10, CV_8UC1, cv::Scalar(1))), core::InputError);
  EXPECT_THROW(residual.SetImage(cv::Mat()), core::InputError);
  TextureModel broken = c.model;
  broken.valid.pop_back();
  EXPECT_THROW(TextureResidual(broken, TextureSampling::kNearest), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
