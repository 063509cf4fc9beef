// Tests of the penalty K(α) and the cost ε(p) (tracker/track/penalty.h, thesis eq. 3.9-3.10),
// with values computed by hand.

#include "tracker/track/penalty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

using plavis::testing::kFewRoundings;
// 0.2 (e⁴ − 1) ≈ 10.7: std::exp's rounding at e⁴ ≈ 55.
constexpr double kExpAtTen = 1e-13;
// ρ(3 + h) − λh² = λh⁴/2 = 1e-17, plus the rounding of 3 + h.
constexpr double kQuarticRemainder = 1e-16;
// The finite-difference slope at γ is λh = 2e-5 (h = 1e-4).
constexpr double kSlopeAtGamma = 1e-4;
// A sum of two penalty terms, up to 11.
constexpr double kSumAtTen = 1e-12;
// e⁹ − 1 ≈ 8103: the rounding of std::exp there (ulp 1.8e-12) and of the sum.
constexpr double kSumAtEightThousand = 1e-9;

TEST(Penalty, IsZeroInsideGammaAndGrowsAsTheThesisWrites) {
  // λ = 1/5, γ = 3: ρ(x) = 0.2 (e^{(|x|−3)²} − 1) for |x| ≥ 3.
  EXPECT_EQ(PenaltyTerm(0), 0);
  EXPECT_EQ(PenaltyTerm(2.999), 0);
  EXPECT_EQ(PenaltyTerm(-2.5), 0);
  EXPECT_EQ(PenaltyTerm(3), 0);                                              // e^0 − 1
  EXPECT_NEAR(PenaltyTerm(4), 0.2 * (M_E - 1), kFewRoundings);               // 0.343656365691809
  EXPECT_NEAR(PenaltyTerm(-4), 0.34365636569180906, kFewRoundings);          // symmetric in x
  EXPECT_NEAR(PenaltyTerm(5), 0.2 * (std::exp(4.0) - 1), kExpAtTen);         // 10.7196300066
  EXPECT_NEAR(PenaltyTerm(3.5), 0.2 * (std::exp(0.25) - 1), kFewRoundings);  // 0.0568050833
}

TEST(Penalty, IsContinuouslyDifferentiableAtGamma) {
  // ρ(γ + h) = λ (e^{h²} − 1) ≈ λ h²: value and slope vanish at γ (C¹, section 3.2.3).
  const double h = 1e-4;
  EXPECT_NEAR(PenaltyTerm(3 + h), 0.2 * h * h,
              kQuarticRemainder);  // + λh⁴/2 and the rounding of 3 + h
  EXPECT_NEAR((PenaltyTerm(3 + h) - PenaltyTerm(3)) / h, 0, kSlopeAtGamma);
}

TEST(Penalty, SumsOverTheParametersWithSettableLambdaAndGamma) {
  const Eigen::Vector3d alpha(4, -5, 1);
  EXPECT_NEAR(Penalty(alpha), 0.2 * (M_E - 1) + 0.2 * (std::exp(4.0) - 1), kSumAtTen);
  PenaltyOptions o;
  o.lambda = 1;
  o.gamma = 2;  // ρ(4) = e^4 − 1, ρ(−5) = e^9 − 1, ρ(1) = 0
  EXPECT_NEAR(Penalty(alpha, o), std::exp(4.0) - 1 + std::exp(9.0) - 1, kSumAtEightThousand);
  o.lambda = 0;
  EXPECT_EQ(Penalty(alpha, o), 0);
}

TEST(Penalty, CostIsTheNormOverTheCountPlusThePenalty) {
  // e = (3, 4): ‖e‖₂ = 5 (the norm, not its square 25), N_e = 2 → 2.5; α = (4, 0) → + ρ(4).
  const Eigen::Vector2d e(3, 4);
  const Eigen::Vector2d alpha(4, 0);
  EXPECT_NEAR(TrackingCost(e, alpha), 2.5 + 0.2 * (M_E - 1), kFewRoundings);
  EXPECT_NEAR(TrackingCost(25.0, 2, alpha.data(), 2), 2.5 + 0.2 * (M_E - 1), kFewRoundings);
  EXPECT_EQ(TrackingCost(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, -1)), 0);
  // Nothing visible: +∞.
  EXPECT_EQ(TrackingCost(0.0, 0, alpha.data(), 2), std::numeric_limits<double>::infinity());
  // exp overflows far out: +∞, never NaN.
  EXPECT_EQ(PenaltyTerm(40), std::numeric_limits<double>::infinity());
}

TEST(Penalty, RejectsNegativeOrNonFiniteOptions) {
  PenaltyOptions o;
  EXPECT_NO_THROW(o.Check());
  o.lambda = -0.1;
  EXPECT_THROW(o.Check(), core::InputError);
  o = {};
  o.gamma = std::nan("");
  try {
    o.Check();
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'gamma'"), std::string::npos);
  }
}

}  // namespace
}  // namespace plavis::tracker
