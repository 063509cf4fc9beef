// The local appearance cost as a least-squares residual (LocalAppearanceCost::Residuals,
// frame_cost.h) on a hand-made model, camera and descriptor planes whose values are computed by
// hand in the comments: each entry, ‖r‖² = ε² with and without the penalty, and
// Levenberg-Marquardt on it finding the α the planes were made for.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "tracker/track/frame_cost.h"
#include "tracker/track/local_least_squares.h"
#include "tracker/track/minpack_lm.h"

namespace plavis::tracker {
namespace {

// The descriptor planes and LA0 are floats (24-bit mantissa): values up to 16 round by ~1e-6.
constexpr double kFloatDescriptors = 1e-6;
// ‖r‖² against ε²: the same float-derived terms summed in double another way.
constexpr double kSameSquares = 1e-9;
// Where Levenberg-Marquardt stops on finite differences (step 0.01) over float descriptors.
constexpr double kFittedAlpha = 1e-4;
// ε at that stop.
constexpr double kFittedCost = 1e-5;

/// u = (100 x + 50 z) / z, v = (100 y + 40 z) / z.
Matrix34 Camera() {
  Matrix34 P;
  P << 100, 0, 50, 0, 0, 100, 40, 0, 0, 0, 1, 0;
  return P;
}

/// Two points at z = 10 (identity pose); one parameter moves point 0 by 1 mm in x per σ:
/// point 0 projects to u = 50 + 10 α, point 1 to u = 60 (v = 40 for both).
ShapeModel Shape() {
  std::vector<ModelPoint> points = {{"a", {"bead"}}, {"b", {"bead"}}};
  Eigen::VectorXd mean(6);
  mean << 0, 0, 10, 1, 0, 10;
  Eigen::MatrixXd modes = Eigen::MatrixXd::Zero(6, 1);
  modes(0, 0) = 1;
  return ShapeModel(points, mean, modes, {"p"});
}

/// Plane c holds 2c + 0.02 u (linear in u: bilinear sampling is exact): point 0 reads
/// 2c + 1 + 0.2 α, point 1 reads 2c + 1.2.
DescriptorPlanes Planes() {
  DescriptorPlanes planes;
  planes.roi = cv::Rect(0, 0, 120, 100);
  for (int c = 0; c < kDescriptorSize; ++c) {
    planes.planes[c] = cv::Mat(100, 120, CV_32F);
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 120; ++x) planes.planes[c].at<float>(y, x) = 2 * c + 0.02f * x;
  }
  return planes;
}

/// LA0 = what the planes show at α = 3.5 (point 0: 2c + 1.7; point 1: 2c + 1.2), M_LA = 0.
LocalAppearanceModel Model() {
  LocalAppearanceModel model;
  model.kind = AppearanceKind::kLaCst;
  model.parameters = {"p"};
  model.points = {0, 1};
  model.point_names = {"a", "b"};
  model.la0.resize(16);
  for (int c = 0; c < 8; ++c) {
    model.la0[c] = 2 * c + 1.7f;
    model.la0[8 + c] = 2 * c + 1.2f;
  }
  model.mla = Eigen::MatrixXf::Zero(16, 1);
  return model;
}

TEST(LocalAppearanceResiduals, AreTheDifferencesOverNePlusThePenaltyAndSquareToEpsilon) {
  const ShapeModel shape = Shape();
  const LocalAppearanceModel model = Model();
  const DescriptorPlanes planes = Planes();
  LocalAppearanceCost cost(shape, model, Camera(), ParameterLayout{1, false});
  cost.SetFrame(&planes);
  ASSERT_EQ(cost.residual_size(), 16);
  ASSERT_EQ(cost.residual_count(), 17);  // N_e = 16, then one per α
  std::vector<double> r(17);

  // α = 0: point 0 differs by 1 − 1.7 = −0.7 on all 8 components, point 1 by 0: ‖e‖ =
  // sqrt(8 · 0.49) = 1.979899, D = ‖e‖ / 16 = 0.12374369, ρ(0) = 0: ε = D.
  double p = 0;
  cost.Residuals(&p, r.data());
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(r[i], -0.7 / 16, kFloatDescriptors) << i;
  for (int i = 8; i < 16; ++i) EXPECT_NEAR(r[i], 0, kFloatDescriptors) << i;
  EXPECT_EQ(r[16], 0);
  double squared = 0;
  for (double x : r) squared += x * x;
  EXPECT_NEAR(std::sqrt(squared), std::sqrt(8 * 0.49) / 16, kFloatDescriptors);
  EXPECT_NEAR(squared, cost(&p) * cost(&p), kSameSquares);

  // α = 5 (beyond γ = 3): point 0 differs by 2 − 1.7 = 0.3: D = sqrt(8 · 0.09) / 16 =
  // 0.05303301; K = ρ(5) = 0.2 (e⁴ − 1) = 10.71963; r_16 = sqrt(K (2 D + K)) and
  // ‖r‖² = D² + K (2D + K) = (D + K)² = ε².
  p = 5;
  cost.Residuals(&p, r.data());
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(r[i], 0.3 / 16, kFloatDescriptors) << i;
  const double d = std::sqrt(8 * 0.09) / 16, k = 0.2 * (std::exp(4.0) - 1);
  EXPECT_NEAR(r[16], std::sqrt(k * (2 * d + k)), kFloatDescriptors);
  squared = 0;
  for (double x : r) squared += x * x;
  EXPECT_NEAR(std::sqrt(squared), d + k, kFloatDescriptors);
  EXPECT_NEAR(std::sqrt(squared), cost(&p), kSameSquares);
}

TEST(LocalAppearanceResiduals, AreInfiniteWhenAPointIsBehindTheCamera) {
  const ShapeModel shape = Shape();
  const LocalAppearanceModel model = Model();
  const DescriptorPlanes planes = Planes();
  LocalAppearanceCost cost(shape, model, Camera(), ParameterLayout{1, true});
  cost.SetFrame(&planes);
  // p = (α, t, r) with tz = −20: both points at z = −10.
  const double p[7] = {0, 0, 0, -20, 0, 0, 0};
  std::vector<double> r(17);
  cost.Residuals(p, r.data());
  for (double x : r) EXPECT_TRUE(std::isinf(x));
}

// The pose prior (pose_prior.h) multiplies ε and every residual by 1 + μ q. p = (α = 0,
// tx = 1 mm): point 0 moves to x = 1, u = 60, reads 2c + 1.2 against LA0's 2c + 1.7 (−0.5);
// point 1 to x = 2, u = 70, reads 2c + 1.4 against 2c + 1.2 (+0.2): ‖e‖ = sqrt(8 · 0.25 +
// 8 · 0.04) = sqrt(2.32), D = ‖e‖ / 16 = 0.0951972. With μ = 0.5, s_t = 1 mm and the reference
// at the identity pose, q = (1 / 1)² = 1: ε' = 1.5 D; with the reference at tx = 1, q = 0.
TEST(LocalAppearanceResiduals, ThePosePriorScalesTheCostAndEveryResidual) {
  const ShapeModel shape = Shape();
  const LocalAppearanceModel model = Model();
  const DescriptorPlanes planes = Planes();
  LocalAppearanceCost cost(shape, model, Camera(), ParameterLayout{1, true});
  cost.SetFrame(&planes);
  const double p[7] = {0, 1, 0, 0, 0, 0, 0};
  const double d = std::sqrt(2.32) / 16;
  EXPECT_NEAR(cost(p), d, kFloatDescriptors);
  PosePriorOptions prior;
  prior.weight = 0.5;
  cost.SetPosePrior(prior, RigidMotion{});
  EXPECT_NEAR(cost(p), 1.5 * d, kFloatDescriptors);
  std::vector<double> r(cost.residual_count());
  cost.Residuals(p, r.data());
  EXPECT_NEAR(r[0], 1.5 * -0.5 / 16, kFloatDescriptors);
  EXPECT_NEAR(r[8], 1.5 * 0.2 / 16, kFloatDescriptors);
  double squared = 0;
  for (double x : r) squared += x * x;
  EXPECT_NEAR(std::sqrt(squared), 1.5 * d, kFloatDescriptors);
  RigidMotion at_p;
  at_p.t = {1, 0, 0};
  cost.SetPosePrior(prior, at_p);
  EXPECT_NEAR(cost(p), d, kFloatDescriptors);
  cost.SetPosePrior(prior, RigidMotion{});
  cost.ClearPosePrior();
  EXPECT_NEAR(cost(p), d, kFloatDescriptors);
  // With the pose held (α alone) the prior does not apply.
  LocalAppearanceCost held(shape, model, Camera(), ParameterLayout{1, false});
  held.SetFrame(&planes);
  held.SetFixedPose(at_p);
  held.SetPosePrior(prior, RigidMotion{});
  EXPECT_NEAR(held(p), d, kFloatDescriptors);
}

TEST(LocalAppearanceResiduals, LevenbergMarquardtFindsTheAlphaThePlanesShow) {
  // The descriptors of point 0 match LA0 at 1 + 0.2 α = 1.7: α = 3.5 (ε = 0 there). The
  // penalty (3.5 > γ = 3) is off (λ = 0) so that the minimum is that α exactly.
  const ShapeModel shape = Shape();
  const LocalAppearanceModel model = Model();
  const DescriptorPlanes planes = Planes();
  PenaltyOptions off;
  off.lambda = 0;
  LocalAppearanceCost cost(shape, model, Camera(), ParameterLayout{1, false}, off);
  cost.SetFrame(&planes);
  MinpackLmOptions o;
  o.difference_step = 0.01;
  MinpackLm solver(1, cost.residual_count(), o);
  const NelderMeadResult fit = FitLocalLeastSquares(solver, cost, Eigen::VectorXd::Zero(1));
  EXPECT_NEAR(fit.x[0], 3.5, kFittedAlpha);
  EXPECT_NEAR(fit.f, 0, kFittedCost);
  EXPECT_EQ(fit.stop, NelderMeadStop::kConverged);
  // With the thesis's penalty, α is pulled below 3.5 (ρ grows beyond 3) but stays above 3
  // (ρ and ρ' vanish at γ, while ε's data term still falls towards 3.5).
  LocalAppearanceCost penalised(shape, model, Camera(), ParameterLayout{1, false});
  penalised.SetFrame(&planes);
  const NelderMeadResult pulled = FitLocalLeastSquares(solver, penalised, Eigen::VectorXd::Zero(1));
  EXPECT_GT(pulled.x[0], 3.0);
  EXPECT_LT(pulled.x[0], 3.5);
}

}  // namespace
}  // namespace plavis::tracker
