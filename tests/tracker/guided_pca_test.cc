#include "tracker/build/guided_pca.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

// Exact data (small integers and their ratios) through PCA and regressions in double: modes,
// factors and correlations to double rounding (1e-12), percentages of order 100 to 1e-10, and
// those after the seven steps on 12 samples, whose rounding accumulates, to 1e-9.
constexpr double kDoubleRounding = 1e-12;
constexpr double kPercentRounding = 1e-10;
constexpr double kSevenStepPercentRounding = 1e-9;

using plavis::testing::MatrixNear;

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// ---------------------------------------------------------------------------------------------
// A two-point example computed by hand. Points A (group "a") and B (group "b"), 3 visemes:
//   v1: A (0, 1, 0), B (1, 2, 0);  v2: A (0, 3, 0), B (3, 2, 0);  v3: A (0, 5, 0), B (2, 5, 0).
// Mean: A (0, 3, 0), B (2, 3, 0). Centred:
//   v1: A (0, -2, 0), B (-1, -1, 0);  v2: A 0, B (1, -1, 0);  v3: A (0, 2, 0), B (0, 2, 0).
// ‖D‖² = 8 + 8 = 16.
// Step s1, PCA on A.y: one column, so f = (-2, 0, 2) (oriented: A.y increases), fᵀf = 8.
//   m = Dᵀf / 8: A (0, 1, 0), B ((2 + 0 + 0) / 8, (2 + 0 + 4) / 8, 0) = (0.25, 0.75, 0).
//   sd(f) = √(8 / 2) = 2: α1 = (-1, 0, 1), mode1 = 2 m = A (0, 2, 0), B (0.5, 1.5, 0).
//   Residual: A 0 everywhere; B v1 (-0.5, 0.5, 0), v2 (1, -1, 0), v3 (-0.5, 0.5, 0): ‖R‖² = 3,
//   so s1 explains (16 − 3) / 16 = 81.25 %.
// Step s2, PCA on B.x, A excluded: f = (-0.5, 1, -0.5) (B.x increases), fᵀf = 1.5,
//   m_B = ((0.25 + 1 + 0.25) / 1.5, (-0.25 - 1 - 0.25) / 1.5, 0) = (1, -1, 0), m_A = 0.
//   sd = √(1.5 / 2) = √0.75: α2 = f / √0.75, mode2 = √0.75 (1, -1, 0) on B. Residual 0: s2
//   explains the remaining 18.75 %.

std::vector<ModelPoint> TwoPoints() { return {{"A", {"a"}}, {"B", {"b"}}}; }

Eigen::MatrixXd TwoPointData() {
  Eigen::MatrixXd d(3, 6);
  d << 0, 1, 0, 1, 2, 0,  //
      0, 3, 0, 3, 2, 0,   //
      0, 5, 0, 2, 5, 0;
  return d;
}

std::vector<GuidedStep> TwoSteps() {
  return {{"s1", {"a"}, "y", {}, "a", "y"}, {"s2", {"b"}, "x", {"a"}, "b", "x"}};
}

TEST(GuidedPca, TwoPointExampleByHand) {
  const GuidedPcaResult r = RunGuidedPca(TwoPointData(), TwoPoints(), TwoSteps());
  const double s = std::sqrt(0.75);
  Eigen::MatrixXd factors(3, 2);
  factors << -1, -0.5 / s,  //
      0, 1 / s,             //
      1, -0.5 / s;
  EXPECT_TRUE(MatrixNear(r.factors, factors, 1e-12));
  Eigen::MatrixXd modes(6, 2);
  modes << 0, 0,  //
      2, 0,       //
      0, 0,       //
      0.5, s,     //
      1.5, -s,    //
      0, 0;
  EXPECT_TRUE(MatrixNear(r.model.modes(), modes, 1e-12));
  Eigen::VectorXd mean(6);
  mean << 0, 3, 0, 2, 3, 0;
  EXPECT_TRUE(MatrixNear(r.model.mean(), mean, 1e-15));
  ASSERT_EQ(r.variance_explained_percent.size(), 2u);
  EXPECT_NEAR(r.variance_explained_percent[0], 81.25, kPercentRounding);
  EXPECT_NEAR(r.variance_explained_percent[1], 18.75, kPercentRounding);
  EXPECT_NEAR(r.cumulative_percent, 100, kPercentRounding);
  EXPECT_TRUE(MatrixNear(r.residual, Eigen::MatrixXd::Zero(3, 6), 1e-12));
  EXPECT_EQ(r.model.parameter_names(), (std::vector<std::string>{"s1", "s2"}));
  // The excluded point's mode is exactly zero, not merely small.
  EXPECT_EQ(r.model.modes()(0, 1), 0.0);
  EXPECT_EQ(r.model.modes()(1, 1), 0.0);
  EXPECT_EQ(r.model.modes()(2, 1), 0.0);
}

TEST(GuidedPca, ExcludedGroupsGetExactlyZeroModesAndKeepTheirVariance) {
  // s1 as above but leaving B out of the regression: B's mode is 0 although B.y correlates with
  // f, B keeps all its variance, and s1 explains only A's 8 of 16.
  std::vector<GuidedStep> steps = {{"s1", {"a"}, "y", {"b"}, "a", "y"}};
  const GuidedPcaResult r = RunGuidedPca(TwoPointData(), TwoPoints(), steps);
  for (int c = 3; c < 6; ++c) EXPECT_EQ(r.model.modes()(c, 0), 0.0) << c;
  EXPECT_NEAR(r.model.modes()(1, 0), 2, kDoubleRounding);
  EXPECT_NEAR(r.variance_explained_percent[0], 50, kPercentRounding);
  Eigen::MatrixXd centred_b(3, 3);
  centred_b << -1, -1, 0, 1, -1, 0, 0, 2, 0;
  EXPECT_TRUE(MatrixNear(r.residual.rightCols(3), centred_b, 1e-12));
}

TEST(GuidedPca, SignConventionOrientsFactorAndMode) {
  std::vector<GuidedStep> steps = TwoSteps();
  steps[0].sign_axis = "-y";  // the parameter now grows as A goes down
  steps[1].sign_axis = "-x";
  const GuidedPcaResult r = RunGuidedPca(TwoPointData(), TwoPoints(), steps);
  EXPECT_TRUE(MatrixNear(r.factors.col(0), Eigen::Vector3d(1, 0, -1), 1e-12));
  EXPECT_NEAR(r.model.modes()(1, 0), -2, kDoubleRounding);
  EXPECT_NEAR(r.model.modes()(3, 1), -std::sqrt(0.75), kDoubleRounding);
  EXPECT_NEAR(r.factors(1, 1), -1 / std::sqrt(0.75), kDoubleRounding);
  // The model is the same: X0 + M α reproduces the data either way.
  const Eigen::MatrixXd model =
      (r.factors * r.model.modes().transpose()).rowwise() + r.model.mean().transpose();
  EXPECT_TRUE(MatrixNear(model, TwoPointData(), 1e-12));
}

// ---------------------------------------------------------------------------------------------
// The thesis's seven steps on data built from seven known displacement fields M_k (mm per σ)
// and uncorrelated unit-SD factors a_k: D = 1 X0ᵀ + A Mᵀ. The fields are built so that, on each
// step's PCA coordinates, the fields still present are mutually orthogonal and the step's own
// field is the largest; with AᵀA = (V − 1) I the SVD then separates them exactly, the regression
// gives back M_k, and the lips fields vanish on LT (lar1's on the lips too), which those steps
// exclude. Every recovered factor and mode is therefore exact up to rounding.

enum Point { kJ1, kJ2, kJ3, kLT, kUL1, kUL2, kLL1, kLL2, kC1, kC2, kAU, kAL, kT1, kT2, kR, kCount };

std::vector<ModelPoint> SyntheticPoints() {
  return {{"J1", {"jaw_line", "bead"}},
          {"J2", {"jaw_line", "bead"}},
          {"J3", {"jaw_line", "bead"}},
          {"LT", {"LT"}},
          {"UL1", {"lips", "upper_lip"}},
          {"UL2", {"lips", "upper_lip"}},
          {"LL1", {"lips", "lower_lip"}},
          {"LL2", {"lips", "lower_lip"}},
          {"C1", {"lips", "lip_corners", "left"}},
          {"C2", {"lips", "lip_corners", "right"}},
          {"AU", {"around_lips", "around_upper_lip", "bead"}},
          {"AL", {"around_lips", "around_lower_lip", "bead"}},
          {"T1", {"throat", "bead"}},
          {"T2", {"throat", "bead"}},
          {"R", {"rigid", "bead"}}};
}

/// The true fields, one column per parameter (jaw1 … lar1), signs as ThesisSteps() orients them.
Eigen::MatrixXd TrueModes() {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(3 * kCount, 7);
  auto set = [&](int point, int axis, int k, double v) { m(3 * point + axis, k) = v; };
  // jaw1: the jaw goes down, carrying the lower lip, the corners, AL and the throat.
  for (int p : {kJ1, kJ2, kJ3}) set(p, 1, 0, -4), set(p, 2, 0, -1);
  set(kLT, 1, 0, -5), set(kLT, 2, 0, -0.5);
  for (int p : {kLL1, kLL2}) set(p, 1, 0, -3);
  for (int p : {kC1, kC2}) set(p, 1, 0, -1);
  set(kAL, 1, 0, -2);
  for (int p : {kT1, kT2}) set(p, 1, 0, -1);
  // lips1: protrusion of every lip point, corners drawn in, the beads around follow.
  for (int p : {kUL1, kUL2, kLL1, kLL2, kC1, kC2}) set(p, 2, 1, 3);
  set(kC1, 0, 1, -2), set(kC2, 0, 1, 2);
  set(kAU, 2, 1, 1), set(kAL, 2, 1, 1);
  // lips2 / lips3: lower / upper lip up with the beads around it.
  for (int p : {kLL1, kLL2, kAL}) set(p, 1, 2, 2);
  for (int p : {kUL1, kUL2, kAU}) set(p, 1, 3, 2);
  // lips4: corners up.
  for (int p : {kC1, kC2}) set(p, 1, 4, 1.5);
  // jaw2: jaw, LT and throat forward.
  for (int p : {kJ1, kJ2, kJ3}) set(p, 2, 5, 2);
  set(kLT, 2, 5, 2.5);
  for (int p : {kT1, kT2}) set(p, 2, 5, 1);
  // lar1: throat up.
  for (int p : {kT1, kT2}) set(p, 1, 6, 3);
  return m;
}

/// V × 7 factors with zero mean, unit SD (n − 1) and exactly zero correlations.
Eigen::MatrixXd TrueFactors(int visemes) {
  Eigen::MatrixXd raw(visemes, 7);
  for (int i = 0; i < visemes; ++i) {
    for (int k = 0; k < 7; ++k) raw(i, k) = std::sin(1.7 * i + 2.3 * k + 0.1 * i * k);
  }
  raw.rowwise() -= raw.colwise().mean();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(raw);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(visemes, 7);
  return q * std::sqrt(visemes - 1.0);
}

Eigen::VectorXd SomeMean() {
  Eigen::VectorXd x0(3 * kCount);
  for (int i = 0; i < 3 * kCount; ++i) x0(i) = 10 * std::cos(0.7 * i) + i;
  return x0;
}

Eigen::MatrixXd SyntheticData(const Eigen::MatrixXd& factors) {
  return (factors * TrueModes().transpose()).rowwise() + SomeMean().transpose();
}

double Correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd ca = a.array() - a.mean(), cb = b.array() - b.mean();
  return ca.dot(cb) / (ca.norm() * cb.norm());
}

TEST(GuidedPca, ThesisStepsRecoverKnownFieldsExactly) {
  const Eigen::MatrixXd a = TrueFactors(12);
  const GuidedPcaResult r = RunGuidedPca(SyntheticData(a), SyntheticPoints());
  EXPECT_EQ(r.model.parameter_names(), kParameterNames);
  EXPECT_TRUE(MatrixNear(r.factors, a, 1e-9));
  EXPECT_TRUE(MatrixNear(r.model.modes(), TrueModes(), 1e-9));
  EXPECT_TRUE(MatrixNear(r.model.mean(), SomeMean(), 1e-12));
  EXPECT_LT(r.residual.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(r.cumulative_percent, 100, kSevenStepPercentRounding);
  // With uncorrelated unit factors, step k removes (V − 1)‖M_k‖² of (V − 1) Σ‖M_j‖²:
  // ‖M‖² = 102.25, 64, 12, 12, 4.5, 20.25, 18 (sum 233), from the fields above.
  const double squared[7] = {102.25, 64, 12, 12, 4.5, 20.25, 18};
  ASSERT_EQ(r.variance_explained_percent.size(), 7u);
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(r.variance_explained_percent[k], 100 * squared[k] / 233, kSevenStepPercentRounding)
        << k;
    EXPECT_NEAR(std::abs(Correlation(r.factors.col(k), a.col(k))), 1, kDoubleRounding) << k;
  }
  // Factors: zero mean and unit sample SD.
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(r.factors.col(k).mean(), 0, kDoubleRounding);
    EXPECT_NEAR(r.factors.col(k).squaredNorm() / 11, 1, kDoubleRounding);
  }
  // LT is out of the lips regressions, LT and the lips out of lar1's: exactly 0.
  for (int k : {1, 2, 3, 4, 6}) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r.model.modes()(3 * kLT + c, k), 0.0) << k;
  }
  for (int p : {kUL1, kUL2, kLL1, kLL2, kC1, kC2}) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r.model.modes()(3 * p + c, 6), 0.0) << p;
  }
}

TEST(GuidedPca, ThesisStepsStayCloseWithMeasurementNoise) {
  const Eigen::MatrixXd a = TrueFactors(40);
  Eigen::MatrixXd data = SyntheticData(a);
  // Deterministic noise, uniform in ±0.05 mm (the fields move points by 1.5 to 5 mm per σ).
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    for (Eigen::Index j = 0; j < data.cols(); ++j) {
      const double u = std::sin(12.9898 * i + 78.233 * j) * 43758.5453;
      data(i, j) += 0.1 * (u - std::floor(u) - 0.5);
    }
  }
  const GuidedPcaResult r = RunGuidedPca(data, SyntheticPoints());
  for (int k = 0; k < 7; ++k) {
    EXPECT_GT(Correlation(r.factors.col(k), a.col(k)), 0.999) << kParameterNames[k];
  }
  EXPECT_GT(r.cumulative_percent, 99.5);
  EXPECT_LT(r.cumulative_percent, 100);
  // Residual = data − model, viseme by viseme.
  const Eigen::MatrixXd model =
      (r.factors * r.model.modes().transpose()).rowwise() + r.model.mean().transpose();
  EXPECT_TRUE(MatrixNear(r.residual, data - model, 1e-10));
  EXPECT_LT(r.residual.cwiseAbs().maxCoeff(), 0.1);
}

TEST(GuidedPca, ThesisStepsFollowSection1_5) {
  const auto steps = ThesisSteps();
  ASSERT_EQ(steps.size(), 7u);
  using V = std::vector<std::string>;
  const V names = {"jaw1", "lips1", "lips2", "lips3", "lips4", "jaw2", "lar1"};
  const std::vector<V> groups = {{"jaw_line", "LT"},
                                 {"lips", "around_lips"},
                                 {"lower_lip", "around_lower_lip"},
                                 {"upper_lip", "around_upper_lip"},
                                 {"lips", "around_lips"},
                                 {"jaw_line", "LT"},
                                 {"throat"}};
  const V axes = {"y", "xyz", "y", "y", "y", "z", "xyz"};
  const std::vector<V> excluded = {{}, {"LT"}, {"LT"}, {"LT"}, {"LT"}, {}, {"lips", "LT"}};
  const V sign_groups = {"LT", "lips", "lower_lip", "upper_lip", "lip_corners", "LT", "throat"};
  const V sign_axes = {"-y", "z", "y", "y", "y", "z", "y"};
  for (std::size_t k = 0; k < 7; ++k) {
    EXPECT_EQ(steps[k].parameter, names[k]);
    EXPECT_EQ(steps[k].pca_groups, groups[k]) << names[k];
    EXPECT_EQ(steps[k].pca_axes, axes[k]) << names[k];
    EXPECT_EQ(steps[k].excluded_groups, excluded[k]) << names[k];
    EXPECT_EQ(steps[k].sign_group, sign_groups[k]) << names[k];
    EXPECT_EQ(steps[k].sign_axis, sign_axes[k]) << names[k];
  }
}

TEST(GuidedPca, AnEmptyGroupNamesTheStepAndTheGroup) {
  std::vector<GuidedStep> steps = TwoSteps();
  steps[1].pca_groups = {"b", "throat"};
  const std::string m = MessageOf([&] { RunGuidedPca(TwoPointData(), TwoPoints(), steps); });
  EXPECT_NE(m.find("step 's2': no point in PCA group 'throat'"), std::string::npos) << m;
  // The thesis steps on points without a throat group.
  std::vector<ModelPoint> points = SyntheticPoints();
  for (int p : {kT1, kT2}) points[p].groups = {"bead"};
  const std::string t = MessageOf([&] { RunGuidedPca(SyntheticData(TrueFactors(12)), points); });
  EXPECT_NE(t.find("step 'lar1': no point in PCA group 'throat'"), std::string::npos) << t;
}

TEST(GuidedPca, NonFiniteDataNameTheVisemeRowAndPoint) {
  Eigen::MatrixXd data = TwoPointData();
  data(1, 4) = std::nan("");  // viseme 2, point B, y
  std::string m = MessageOf([&] { RunGuidedPca(data, TwoPoints(), TwoSteps()); });
  EXPECT_NE(m.find("viseme row 2 (1-based), point 'B', y: not a finite number"), std::string::npos)
      << m;
  data(1, 4) = 0;
  data(2, 0) = INFINITY;
  m = MessageOf([&] { RunGuidedPca(data, TwoPoints(), TwoSteps()); });
  EXPECT_NE(m.find("viseme row 3 (1-based), point 'A', x"), std::string::npos) << m;
}

TEST(GuidedPca, RejectsTooFewVisemesAndMalformedInput) {
  std::string m =
      MessageOf([&] { RunGuidedPca(TwoPointData().topRows(1), TwoPoints(), TwoSteps()); });
  EXPECT_NE(m.find("1 viseme(s); at least 2 are needed"), std::string::npos) << m;
  m = MessageOf([&] { RunGuidedPca(TwoPointData().leftCols(5), TwoPoints(), TwoSteps()); });
  EXPECT_NE(m.find("5 columns for 2 points"), std::string::npos) << m;
  auto with = [&](const std::function<void(std::vector<GuidedStep>&)>& edit) {
    std::vector<GuidedStep> steps = TwoSteps();
    edit(steps);
    return MessageOf([&] { RunGuidedPca(TwoPointData(), TwoPoints(), steps); });
  };
  EXPECT_NE(with([](auto& s) { s[0].pca_axes = "yw"; }).find("step 's1': PCA axes 'yw'"),
            std::string::npos);
  EXPECT_NE(with([](auto& s) { s[0].pca_axes = "yy"; }).find("PCA axes 'yy'"), std::string::npos);
  EXPECT_NE(with([](auto& s) { s[1].sign_axis = "up"; }).find("step 's2': sign axis 'up'"),
            std::string::npos);
  EXPECT_NE(with([](auto& s) { s[1].sign_group = "a"; }).find("step 's2': sign group 'a'"),
            std::string::npos);
  EXPECT_NE(with([](auto& s) { s[1].parameter = "s1"; }).find("given twice"), std::string::npos);
  // A third step on A.y finds nothing left: s1 took all of it.
  EXPECT_NE(with([](auto& s) {
              s.push_back({"s3", {"a"}, "y", {}, "a", "y"});
            }).find("step 's3': its PCA coordinates have no variance left"),
            std::string::npos);
  Eigen::MatrixXd constant = Eigen::MatrixXd::Ones(3, 6);
  EXPECT_NE(MessageOf([&] { RunGuidedPca(constant, TwoPoints(), TwoSteps()); }).find("no variance"),
            std::string::npos);
}

}  // namespace
}  // namespace plavis::tracker
