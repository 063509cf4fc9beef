#include "analysis/stat_tests.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/test_util.h"

// Expected values come from R 4.2.2 (base R only) and are re-derived by
//   Rscript tests/r/stat_tests.R
// which prints them with 15 significant digits; each literal names the R call behind it.

namespace plavis::analysis {
namespace {

// Half a unit of the 4th decimal: p as R rounds it to 4 decimals (0.0455).
constexpr double kRoundedTo4Decimals = 5e-5;

/// Relative tolerance against R's 15-significant-digit output (covers printing and the small
/// differences between R's and Boost's distribution functions).
constexpr double kRel = 1e-10;

void ExpectRel(double actual, double expected, const char* what) {
  EXPECT_NEAR(actual, expected, kRel * std::abs(expected)) << what;
}

using testing::InputErrorOf;

// ---- McNemar -----------------------------------------------------------------------------------

TEST(McNemar, ThesisCheckFourToZero) {
  // The thesis reports chi2(1) = 4.00, p = 0.046 for the uncorrected statistic.
  const auto r = McNemar(4, 0);
  ASSERT_TRUE(r.chi2 && r.p && r.chi2_corrected && r.p_corrected);
  EXPECT_DOUBLE_EQ(*r.chi2, 4);
  // mcnemar.test(matrix(c(7, 0, 4, 9), 2), correct = FALSE)$p.value
  ExpectRel(*r.p, 0.0455002638963585, "p");
  EXPECT_NEAR(*r.p, 0.0455, kRoundedTo4Decimals);
  EXPECT_EQ(std::round(*r.p * 1000) / 1000, 0.046);  // as printed in the thesis
  // mcnemar.test(matrix(c(7, 0, 4, 9), 2), correct = TRUE)
  EXPECT_DOUBLE_EQ(*r.chi2_corrected, 2.25);
  ExpectRel(*r.p_corrected, 0.133614402537715, "p_corrected");
  // binom.test(0, 4, p = 0.5)$p.value
  EXPECT_DOUBLE_EQ(r.p_exact, 0.125);
}

TEST(McNemar, MatchesRForUnequalCounts) {
  {
    const auto r = McNemar(12, 5);
    ASSERT_TRUE(r.chi2 && r.p && r.chi2_corrected && r.p_corrected);
    // mcnemar.test(matrix(c(7, 5, 12, 9), 2), correct = FALSE / TRUE)
    ExpectRel(*r.chi2, 2.88235294117647, "chi2");
    ExpectRel(*r.p, 0.0895550744136431, "p");
    ExpectRel(*r.chi2_corrected, 2.11764705882353, "chi2_corrected");
    ExpectRel(*r.p_corrected, 0.145610095396868, "p_corrected");
    // binom.test(5, 17, p = 0.5)$p.value
    ExpectRel(r.p_exact, 0.143463134765625, "p_exact");
  }
  {
    const auto r = McNemar(30, 45);
    ASSERT_TRUE(r.chi2 && r.p && r.chi2_corrected && r.p_corrected);
    // mcnemar.test(matrix(c(7, 45, 30, 9), 2), correct = FALSE / TRUE)
    ExpectRel(*r.chi2, 3, "chi2");
    ExpectRel(*r.p, 0.0832645166635506, "p");
    ExpectRel(*r.chi2_corrected, 2.61333333333333, "chi2_corrected");
    ExpectRel(*r.p_corrected, 0.105968809127203, "p_corrected");
    // binom.test(45, 75, p = 0.5)$p.value
    ExpectRel(r.p_exact, 0.105342268874605, "p_exact");
  }
}

TEST(McNemar, CorrectionNeverGoesBelowZero) {
  // mcnemar.test(matrix(c(7, 3, 3, 9), 2), correct = TRUE): statistic 0, p 1 (R applies no
  // correction when a = b); binom.test(3, 6)$p.value = 1.
  const auto equal = McNemar(3, 3);
  ASSERT_TRUE(equal.chi2 && equal.chi2_corrected && equal.p_corrected);
  EXPECT_EQ(*equal.chi2, 0);
  EXPECT_EQ(*equal.p, 1);
  EXPECT_EQ(*equal.chi2_corrected, 0);
  EXPECT_EQ(*equal.p_corrected, 1);
  EXPECT_EQ(equal.p_exact, 1);
  // mcnemar.test(matrix(c(7, 0, 1, 9), 2), correct = FALSE / TRUE): 1, 0.317310507862914 / 0, 1.
  const auto one = McNemar(1, 0);
  ExpectRel(*one.p, 0.317310507862914, "p");
  EXPECT_EQ(*one.chi2_corrected, 0);
  EXPECT_EQ(*one.p_corrected, 1);
  EXPECT_EQ(one.p_exact, 1);  // binom.test(0, 1)$p.value
}

TEST(McNemar, NoDiscordantPairsGivesNullStatistic) {
  const auto r = McNemar(0, 0);
  EXPECT_FALSE(r.chi2.has_value());
  EXPECT_FALSE(r.p.has_value());
  EXPECT_FALSE(r.chi2_corrected.has_value());
  EXPECT_FALSE(r.p_corrected.has_value());
  EXPECT_EQ(r.p_exact, 1);
}

TEST(McNemar, RejectsCountsThatAreNotWholeNumbers) {
  EXPECT_EQ(InputErrorOf([] { McNemar(-1, 2); }),
            "McNemar: count a = -1, expected a non-negative whole number");
  EXPECT_EQ(InputErrorOf([] { McNemar(3, 2.5); }),
            "McNemar: count b = 2.5, expected a non-negative whole number");
  EXPECT_THROW(McNemar(std::nan(""), 1), core::InputError);
  EXPECT_THROW(McNemar(1, std::numeric_limits<double>::infinity()), core::InputError);
}

TEST(McNemarPaired, CountsDiscordantPairs) {
  const std::vector<bool> x = {1, 1, 0, 1, 1, 1, 0, 1, 1, 0, 1, 1, 1, 0, 1};
  const std::vector<bool> y = {0, 1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 0, 0, 1};
  const auto r = McNemarPaired(x, y);
  EXPECT_EQ(r.a, 6);
  EXPECT_EQ(r.b, 1);
  // mcnemar.test(factor(px, c(TRUE, FALSE)), factor(py, c(TRUE, FALSE)), correct = FALSE)
  ASSERT_TRUE(r.chi2 && r.p);
  ExpectRel(*r.chi2, 3.57142857142857, "chi2");
  ExpectRel(*r.p, 0.058781721355359, "p");
}

TEST(McNemarPaired, RejectsDifferentSizes) {
  EXPECT_EQ(InputErrorOf([] {
              McNemarPaired({true, false}, {true});
            }),
            "McNemarPaired: x has 2 outcomes, y has 1; expected one pair per participant or item");
}

// ---- Repeated-measures ANOVA -------------------------------------------------------------------

/// 6 subjects × A (3 levels) × B (2 levels), cells a1b1 a1b2 a2b1 a2b2 a3b1 a3b2 (Y2 in the R
/// script).
WithinSubjectData ThreeByTwo() {
  WithinSubjectData d;
  d.factor_names = {"A", "B"};
  d.levels = {{"a1", "a2", "a3"}, {"b1", "b2"}};
  d.values = {{0.62, 0.70, 0.55, 0.71, 0.40, 0.66}, {0.71, 0.74, 0.60, 0.69, 0.52, 0.70},
              {0.55, 0.69, 0.48, 0.68, 0.31, 0.59}, {0.80, 0.83, 0.77, 0.79, 0.58, 0.81},
              {0.66, 0.72, 0.52, 0.75, 0.45, 0.63}, {0.59, 0.78, 0.50, 0.66, 0.38, 0.72}};
  return d;
}

/// 8 subjects × one factor of 4 levels (Y1 in the R script).
WithinSubjectData EightByFour() {
  WithinSubjectData d;
  d.factor_names = {"snr"};
  d.levels = {{"s1", "s2", "s3", "s4"}};
  d.values = {{12, 15, 19, 30}, {10, 14, 15, 22}, {14, 13, 20, 35}, {9, 12, 14, 18},
              {11, 16, 22, 33}, {13, 15, 17, 21}, {8, 11, 16, 27},  {15, 17, 21, 24}};
  return d;
}

struct ExpectedEffect {
  const char* name;
  double df, df_error, ss, ss_error, F, p, eta2, eps, p_gg;
};

void ExpectEffect(const AnovaEffect& e, const ExpectedEffect& x) {
  SCOPED_TRACE(x.name);
  EXPECT_EQ(e.name, x.name);
  EXPECT_EQ(e.df_effect, x.df);
  EXPECT_EQ(e.df_error, x.df_error);
  ExpectRel(e.ss_effect, x.ss, "ss_effect");
  ExpectRel(e.ss_error, x.ss_error, "ss_error");
  ExpectRel(e.F, x.F, "F");
  ExpectRel(e.p, x.p, "p");
  ExpectRel(e.partial_eta2, x.eta2, "partial_eta2");
  ExpectRel(e.gg_epsilon, x.eps, "gg_epsilon");
  ExpectRel(e.p_gg, x.p_gg, "p_gg");
}

TEST(RmAnova, TwoFactorsMatchAovAndSphericity) {
  const auto r = RmAnova(ThreeByTwo());
  EXPECT_EQ(r.subjects, 6);
  ASSERT_EQ(r.effects.size(), 3u);
  // summary(aov(y ~ A * B + Error(subject / (A * B))))[["Error: subject:A"]] etc. for df, SS,
  // F, p; eta2 = SS / (SS + SS_err); eps = tr(S)^2 / (df tr(S^2)) with S = cov(Y2 %*% C) for
  // the orthonormal Helmert contrasts C of the effect (checked in the script against
  // stats:::sphericity, as used by anova.mlm(test = "Spherical")); p_gg = pf(F, eps df,
  // eps df_err, lower.tail = FALSE) (checked against anova.mlm's "G-G Pr").
  ExpectEffect(r.effects[0],
               {"A", 2, 10, 0.113005555555556, 0.00939444444444444, 60.1448846836191,
                2.66347376529365e-06, 0.923248002904866, 0.676806323938535, 8.41239734086855e-05});
  ExpectEffect(r.effects[1], {"B", 1, 5, 0.227211111111111, 0.0227555555555556, 49.92431640625,
                              0.000878135010458549, 0.908965639863093, 1, 0.000878135010458549});
  ExpectEffect(r.effects[2],
               {"A:B", 2, 10, 0.0379055555555555, 0.0118277777777778, 16.0239549084077,
                0.000760813025952187, 0.762176050044683, 0.544627680908693, 0.00811886091049183});
}

TEST(RmAnova, TwoLevelFactorHasEpsilonExactlyOne) {
  const auto b = RmAnova(ThreeByTwo()).effects[1];
  EXPECT_EQ(b.gg_epsilon, 1);
  EXPECT_EQ(b.p_gg, b.p);
}

TEST(RmAnova, OneFactorMatchesAovAndBoxEpsilon) {
  const auto r = RmAnova(EightByFour());
  EXPECT_EQ(r.subjects, 8);
  ASSERT_EQ(r.effects.size(), 1u);
  // summary(aov(y ~ snr + Error(subject / snr)))[["Error: subject:snr"]]; eps from the contrast
  // covariance, equal in the script to Box's double-centred-covariance formula and to
  // stats:::sphericity.
  ExpectEffect(r.effects[0],
               {"snr", 3, 21, 993.593750000001, 180.65625, 38.4993945684138, 1.02252720040305e-08,
                0.846151799020652, 0.399166042983927, 0.00015145524791915});
}

TEST(RmAnova, TwoSubjectsGiveLowerBoundEpsilon) {
  WithinSubjectData d;
  d.factor_names = {"A"};
  d.levels = {{"x", "y", "z"}};
  d.values = {{1, 2, 4}, {2, 2, 5}};
  const auto e = RmAnova(d).effects.at(0);
  // summary(aov(y ~ A + Error(subject / A))) on Y3; with 2 subjects S has rank 1 and
  // eps = 1 / (k - 1).
  ExpectRel(e.ss_effect, 10.3333333333333, "ss_effect");
  ExpectRel(e.ss_error, 0.333333333333332, "ss_error");
  ExpectRel(e.F, 31.0000000000001, "F");
  ExpectRel(e.p, 0.0312499999999999, "p");
  ExpectRel(e.gg_epsilon, 0.5, "gg_epsilon");
  ExpectRel(e.p_gg, 0.113134082257321, "p_gg");  // pf(31, 1, 1, lower.tail = FALSE)
}

TEST(RmAnova, SwappingTheFactorsSwapsTheMainEffects) {
  // Property check of the cell order: the same data with B as the first factor.
  const auto ab = ThreeByTwo();
  WithinSubjectData ba;
  ba.factor_names = {"B", "A"};
  ba.levels = {ab.levels[1], ab.levels[0]};
  for (const auto& row : ab.values) {
    std::vector<double> swapped;
    for (int b = 0; b < 2; ++b) {
      for (int a = 0; a < 3; ++a) swapped.push_back(row[a * 2 + b]);
    }
    ba.values.push_back(swapped);
  }
  const auto r1 = RmAnova(ab), r2 = RmAnova(ba);
  const int map[3] = {1, 0, 2};  // A, B, A:B of r1 are B, A, B:A of r2
  for (int i = 0; i < 3; ++i) {
    const auto &e1 = r1.effects[i], &e2 = r2.effects[map[i]];
    ExpectRel(e2.F, e1.F, "F");
    ExpectRel(e2.ss_error, e1.ss_error, "ss_error");
    ExpectRel(e2.gg_epsilon, e1.gg_epsilon, "gg_epsilon");
  }
  EXPECT_EQ(r2.effects[2].name, "B:A");
}

TEST(RmAnova, IdenticalSubjectsGiveInfiniteOrUndefinedF) {
  WithinSubjectData d;
  d.factor_names = {"A"};
  d.levels = {{"x", "y", "z"}};
  d.values = {{0.1, 0.5, 0.3}, {0.1, 0.5, 0.3}, {0.1, 0.5, 0.3}};
  const auto same = RmAnova(d).effects.at(0);
  EXPECT_EQ(same.F, std::numeric_limits<double>::infinity());
  EXPECT_EQ(same.p, 0);
  EXPECT_EQ(same.p_gg, 0);
  EXPECT_TRUE(std::isnan(same.gg_epsilon));

  d.values = {{0.3, 0.3, 0.3}, {0.7, 0.7, 0.7}, {1, 1, 1}};  // e.g. at ceiling
  const auto flat = RmAnova(d).effects.at(0);
  EXPECT_TRUE(std::isnan(flat.F));
  EXPECT_TRUE(std::isnan(flat.p));
}

TEST(RmAnova, RejectsTooFewSubjects) {
  auto d = EightByFour();
  d.values.resize(1);
  EXPECT_EQ(InputErrorOf([&] { RmAnova(d); }), "RmAnova: 1 subject(s), expected at least 2");
}

TEST(RmAnova, RejectsRaggedData) {
  auto d = ThreeByTwo();
  d.values[2].pop_back();
  EXPECT_EQ(InputErrorOf([&] { RmAnova(d); }), "RmAnova: subject 3 has 5 cells, expected 6");
}

TEST(RmAnova, RejectsNonFiniteCells) {
  auto d = ThreeByTwo();
  d.values[1][3] = std::nan("");
  EXPECT_EQ(InputErrorOf([&] { RmAnova(d); }),
            "RmAnova: subject 2, cell 4 (A=a2, B=b2) is nan, expected a finite value");
  d.values[1][3] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(RmAnova(d), core::InputError);
}

TEST(RmAnova, RejectsBadDesigns) {
  auto d = EightByFour();
  d.levels = {{"only"}};
  for (auto& row : d.values) row.resize(1);
  EXPECT_EQ(InputErrorOf([&] { RmAnova(d); }),
            "RmAnova: factor 'snr' has 1 level(s), expected at least 2");
  WithinSubjectData three;
  three.factor_names = {"A", "B", "C"};
  EXPECT_EQ(InputErrorOf([&] { RmAnova(three); }), "RmAnova: 3 factors, expected 1 or 2");
  WithinSubjectData mismatch = ThreeByTwo();
  mismatch.levels.pop_back();
  EXPECT_EQ(InputErrorOf([&] { RmAnova(mismatch); }),
            "RmAnova: 2 factor names but 1 lists of levels");
}

// ---- Paired t-test -----------------------------------------------------------------------------

TEST(PairedTTest, MatchesRTTest) {
  const std::vector<double> x = {0.71, 0.64, 0.80, 0.55, 0.68, 0.77, 0.59, 0.73, 0.66, 0.70};
  const std::vector<double> y = {0.62, 0.60, 0.71, 0.57, 0.61, 0.69, 0.52, 0.70, 0.58, 0.66};
  const auto r = PairedTTest(x, y);
  // t.test(tx, ty, paired = TRUE)
  ExpectRel(r.mean_difference, 0.057, "mean_difference");
  ExpectRel(r.t, 5.20095700294965, "t");
  EXPECT_EQ(r.df, 9);
  ExpectRel(r.p, 0.000563335607139583, "p");
  ExpectRel(r.ci_low, 0.0322078399789944, "ci_low");
  ExpectRel(r.ci_high, 0.0817921600210057, "ci_high");

  // t.test(c(1, 2, 3), c(1.5, 1, 4), paired = TRUE): a negative, non-significant difference.
  const auto s = PairedTTest({1, 2, 3}, {1.5, 1, 4});
  ExpectRel(s.mean_difference, -0.166666666666667, "mean_difference");
  ExpectRel(s.t, -0.277350098112615, "t");
  EXPECT_EQ(s.df, 2);
  ExpectRel(s.p, 0.807549910270125, "p");
  ExpectRel(s.ci_low, -2.7522391729378, "ci_low");
  ExpectRel(s.ci_high, 2.41890583960446, "ci_high");
}

TEST(PairedTTest, RejectsBadInput) {
  EXPECT_EQ(InputErrorOf([] {
              PairedTTest({1, 2}, {1});
            }),
            "PairedTTest: x has 2 values, y has 1; expected one pair per participant");
  EXPECT_EQ(InputErrorOf([] { PairedTTest({1}, {2}); }),
            "PairedTTest: 1 pair(s), expected at least 2");
  EXPECT_EQ(InputErrorOf([] {
              PairedTTest({1, 2, 3}, {1, std::nan(""), 2});
            }),
            "PairedTTest: pair 2 is (2, nan), expected finite values");
  // t.test stops with "data are essentially constant" here.
  EXPECT_EQ(InputErrorOf([] {
              PairedTTest({1.5, 2.5, 3.5}, {1, 2, 3});
            }),
            "PairedTTest: the differences are constant (all 0.5), t is undefined");
  EXPECT_THROW(PairedTTest({1, 2}, {1, 2}), core::InputError);
}

// ---- Holm --------------------------------------------------------------------------------------

TEST(HolmAdjust, MatchesPAdjust) {
  // p.adjust(c(0.01, 0.04, 0.03, 0.005, 0.2, 0.04, 0.5), method = "holm"): ties share a value.
  const auto a = HolmAdjust({0.01, 0.04, 0.03, 0.005, 0.2, 0.04, 0.5});
  const std::vector<double> ea = {0.06, 0.16, 0.15, 0.035, 0.4, 0.16, 0.5};
  ASSERT_EQ(a.size(), ea.size());
  for (std::size_t i = 0; i < a.size(); ++i) ExpectRel(a[i], ea[i], "holm");
  // p.adjust(c(0.02, 0.001, 0.019), method = "holm"): the cumulative maximum lifts 0.02 * 1.
  const auto b = HolmAdjust({0.02, 0.001, 0.019});
  ExpectRel(b.at(0), 0.038, "cummax");
  ExpectRel(b.at(1), 0.003, "smallest");
  ExpectRel(b.at(2), 0.038, "second");
  // p.adjust(c(0.4, 0.6, 0.35), method = "holm"): capped at 1.
  EXPECT_EQ(HolmAdjust({0.4, 0.6, 0.35}), (std::vector<double>{1, 1, 1}));
  EXPECT_TRUE(HolmAdjust({}).empty());
  EXPECT_EQ(HolmAdjust({0.03}), (std::vector<double>{0.03}));
}

TEST(HolmAdjust, RejectsValuesThatAreNotProbabilities) {
  EXPECT_EQ(InputErrorOf([] {
              HolmAdjust({0.1, 1.5});
            }),
            "HolmAdjust: p-value 2 is 1.5, expected a probability in [0, 1]");
  EXPECT_THROW(HolmAdjust({std::nan("")}), core::InputError);
  EXPECT_THROW(HolmAdjust({-0.01}), core::InputError);
}

// ---- Chi-squared -------------------------------------------------------------------------------

TEST(ChiSquaredUpperTail, MatchesPchisq) {
  // pchisq(x, df, lower.tail = FALSE)
  ExpectRel(ChiSquaredUpperTail(3.84, 1), 0.0500435212487052, "(3.84, 1)");
  ExpectRel(ChiSquaredUpperTail(10, 4), 0.0404276819945128, "(10, 4)");
  ExpectRel(ChiSquaredUpperTail(0.5, 2.5), 0.863883628458589, "(0.5, 2.5)");
  ExpectRel(ChiSquaredUpperTail(150, 3), 2.63491392848804e-32, "(150, 3)");
  EXPECT_EQ(ChiSquaredUpperTail(0, 2), 1);
  EXPECT_EQ(ChiSquaredUpperTail(std::numeric_limits<double>::infinity(), 2), 0);
}

TEST(ChiSquaredUpperTail, RejectsBadArguments) {
  EXPECT_EQ(InputErrorOf([] { ChiSquaredUpperTail(1, 0); }),
            "ChiSquaredUpperTail: df = 0, expected a positive finite number");
  EXPECT_THROW(ChiSquaredUpperTail(std::nan(""), 1), core::InputError);
  EXPECT_THROW(ChiSquaredUpperTail(1, std::nan("")), core::InputError);
}

}  // namespace
}  // namespace plavis::analysis
