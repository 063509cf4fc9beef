#include "analysis/measures.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

using plavis::testing::kFewRoundings;
using plavis::testing::kPrinted15Digits;
using plavis::testing::kPrinted15DigitsBits;
using plavis::testing::kROverTable;
using plavis::testing::kROverTableThroughExp2;
// I and T: sums and differences of a few entropies, each a short sum of p·log2 p.
constexpr double kSumOfEntropies = 1e-14;
// d_s = 2^((H(M) − H(s) − H_ε)/ε) by hand: 2^x/ε multiplies the rounding of x by ~11.
constexpr double kThroughExp2ByHand = 1e-12;
// The bootstrap interval's width against ±1.96 binomial SE (0.033 wide): within 15 %.
constexpr double kIntervalWidth = 0.005;

ConfusionMatrix Thesis(const std::string& condition) {
  return ReadCountTable(testing::TestData("thesis/thesis-table5.3-" + condition + ".tsv").string(),
                        Orientation::kStimuliAsColumns);
}

ConfusionMatrix Square(const std::vector<std::string>& labels, const Eigen::MatrixXd& counts) {
  ConfusionMatrix m = ConfusionMatrix::Zero(labels, labels);
  m.counts = counts;
  return m;
}

// A 2×2 matrix worked by hand: stimuli {b, d}, 3 correct and 1 confusion each.
// N = 8, ε = 2/8 = 0.25, H(s) = H(r) = 1 bit,
// H(M) = -2(3/8)log2(3/8) - 2(1/8)log2(1/8) = 0.75 log2(8/3) + 0.75 = 1.81127812445913,
// H_ε = H(0.25) = 0.811278124459133, d_s = 2^((1.811278 - 1 - 0.811278)/0.25) = 2^0 = 1
// (one error category per stimulus, as there is a single alternative),
// I = H(s) + H(r) - H(M) = 0.188721875540867 = T (H(s) = 1).
TEST(Measures, TwoByTwoByHand) {
  Eigen::MatrixXd c(2, 2);
  c << 3, 1, 1, 3;
  const MatrixMeasures m = ComputeMeasures(Square({"b", "d"}, c));
  EXPECT_EQ(m.n, 8);
  EXPECT_NEAR(*m.error_rate.value, 0.25, kFewRoundings);
  EXPECT_NEAR(*m.identification_rate.value, 0.75, kFewRoundings);
  EXPECT_NEAR(*m.H_s.value, 1.0, kFewRoundings);
  EXPECT_NEAR(*m.H_r.value, 1.0, kFewRoundings);
  EXPECT_NEAR(*m.H_M.value, 1.81127812445913, kPrinted15DigitsBits);
  EXPECT_NEAR(*m.H_error.value, 0.811278124459133, kPrinted15DigitsBits);
  EXPECT_NEAR(*m.error_dispersion.value, 1.0, kThroughExp2ByHand);
  EXPECT_NEAR(*m.I.value, 0.188721875540867, kPrinted15DigitsBits);
  EXPECT_NEAR(*m.T.value, 0.188721875540867, kPrinted15DigitsBits);
  // Miller-Madow: m_r = 2, m_sr = 4: I_MM = I + (1 - 3)/(2·8·ln 2) = I - 0.180336880111120.
  EXPECT_NEAR(*m.I_miller_madow.value, 0.188721875540867 - 0.180336880111120, kPrinted15DigitsBits);
}

// Rectangular: stimuli {b, d}, responses {b, d, x}; row b = (2, 0, 2), row d = (0, 4, 0).
// N = 8, 6 correct, ε = 0.25; p(r) = (1/4, 1/2, 1/4): H(r) = 1.5; the occupied cells are
// 2/8, 2/8, 4/8: H(M) = 1.5; I = 1 + 1.5 - 1.5 = 1 bit, T = 1 (the response tells the stimulus);
// d_s = 2^((1.5 - 1 - 0.811278124459133)/0.25) = 2^-1.24511249783653 = 0.421875…
TEST(Measures, RectangularWithResponsesOutsideTheStimulusSet) {
  ConfusionMatrix m = ConfusionMatrix::Zero({"b", "d"}, {"b", "d", "x"});
  m.counts << 2, 0, 2, 0, 4, 0;
  const MatrixMeasures r = ComputeMeasures(m);
  EXPECT_NEAR(*r.error_rate.value, 0.25, kFewRoundings);
  EXPECT_NEAR(*r.H_r.value, 1.5, kFewRoundings);
  EXPECT_NEAR(*r.H_M.value, 1.5, kFewRoundings);
  EXPECT_NEAR(*r.I.value, 1.0, kSumOfEntropies);
  EXPECT_NEAR(*r.T.value, 1.0, kSumOfEntropies);
  EXPECT_NEAR(*r.error_dispersion.value, std::exp2(-1.24511249783653), kThroughExp2ByHand);
  EXPECT_NEAR(*r.stimulus_rate[0].value, 0.5, kFewRoundings);
  EXPECT_NEAR(*r.stimulus_rate[1].value, 1.0, kFewRoundings);
}

// Expected values from tests/r/measures.R (base R, independent of this code).
struct ThesisCase {
  const char* condition;
  double hr, hm, eps, he, ds, i, t, imm;
};
constexpr ThesisCase kThesis[] = {
    {"nil", 3.26097968345131, 5.68463646061368, 0.553921568627451, 0.991594287996017,
     5.56077356475353, 0.898271317724984, 0.270406610879831, 0.877762417633916},
    {"natural", 3.30443667210358, 4.37424855800207, 0.219607843137255, 0.759450789316066,
     2.52031311254319, 2.25211620898888, 0.677954532626703, 2.23726493650914},
    {"plf", 3.29854807928565, 4.91982181688272, 0.329411764705882, 0.914324246431782,
     4.21379936105437, 1.7006543572903, 0.511947973801029, 1.68226706755348},
};

TEST(Measures, ThesisTable53MatchesR) {
  for (const ThesisCase& c : kThesis) {
    SCOPED_TRACE(c.condition);
    const MatrixMeasures m = ComputeMeasures(Thesis(c.condition));
    EXPECT_EQ(m.n, 3060);                                     // eq. 5.1: 10 stimuli × 306
    EXPECT_NEAR(*m.H_s.value, std::log2(10.0), kROverTable);  // eq. 5.2: equiprobable stimuli
    EXPECT_NEAR(*m.H_r.value, c.hr, kROverTable);
    EXPECT_NEAR(*m.H_M.value, c.hm, kROverTable);
    EXPECT_NEAR(*m.error_rate.value, c.eps, kPrinted15Digits);
    EXPECT_NEAR(*m.H_error.value, c.he, kROverTable);
    EXPECT_NEAR(*m.error_dispersion.value, c.ds, kROverTableThroughExp2);
    EXPECT_NEAR(*m.I.value, c.i, kROverTable);
    EXPECT_NEAR(*m.T.value, c.t, kROverTable);
    EXPECT_NEAR(*m.I_miller_madow.value, c.imm, kROverTable);
  }
}

// The plf error rate by hand: the diagonal of table 5.3 plf sums to
// 280+252+221+185+152+208+116+172+213+253 = 2052, so ε = 1 - 2052/3060 = 1008/3060.
TEST(Measures, ThesisPlfErrorRateByHand) {
  EXPECT_DOUBLE_EQ(*ComputeMeasures(Thesis("plf")).error_rate.value, 1008.0 / 3060.0);
}

TEST(Measures, DegenerateCasesAreNullWithAReason) {
  // ε = 0: no dispersion.
  Eigen::MatrixXd perfect(2, 2);
  perfect << 5, 0, 0, 5;
  const MatrixMeasures p = ComputeMeasures(Square({"b", "d"}, perfect));
  EXPECT_FALSE(p.error_dispersion.has_value());
  EXPECT_NE(p.error_dispersion.reason.find("no errors"), std::string::npos);
  EXPECT_EQ(*p.H_error.value, 0.0);
  EXPECT_NEAR(*p.T.value, 1.0, kFewRoundings);

  // A single stimulus: H(s) = 0, T undefined.
  ConfusionMatrix one = ConfusionMatrix::Zero({"b"}, {"b", "d"});
  one.counts << 3, 1;
  const MatrixMeasures o = ComputeMeasures(one);
  EXPECT_EQ(*o.H_s.value, 0.0);
  EXPECT_FALSE(o.T.has_value());
  EXPECT_NE(o.T.reason.find("H(s) = 0"), std::string::npos);

  // No trials at all.
  const MatrixMeasures e = ComputeMeasures(ConfusionMatrix::Zero({"b", "d"}, {"b", "d"}));
  EXPECT_FALSE(e.identification_rate.has_value());
  EXPECT_EQ(e.identification_rate.reason, "no trials");
  EXPECT_FALSE(e.stimulus_rate[0].has_value());

  // An empty stimulus row: its own rate is null, the others are not.
  Eigen::MatrixXd partial(2, 2);
  partial << 0, 0, 1, 3;
  const MatrixMeasures q = ComputeMeasures(Square({"b", "d"}, partial));
  EXPECT_FALSE(q.stimulus_rate[0].has_value());
  EXPECT_NEAR(*q.stimulus_rate[1].value, 0.75, kFewRoundings);

  // ε = 1: every answer wrong. H_ε = 0 and d_s = 2^(H(M) - H(s)): here each stimulus has a
  // single (wrong) answer, H(M) = H(s) = 1, so d_s = 1 error category.
  Eigen::MatrixXd swapped(2, 2);
  swapped << 0, 4, 4, 0;
  const MatrixMeasures w = ComputeMeasures(Square({"b", "d"}, swapped));
  EXPECT_EQ(*w.error_rate.value, 1.0);
  EXPECT_EQ(*w.H_error.value, 0.0);
  EXPECT_NEAR(*w.error_dispersion.value, 1.0, kFewRoundings);
}

// Table 5.4 (withheld from our copy of the thesis) derived from table 5.3 plf by
// tests/r/measures.R; a few entries checked by hand too: S(b,v) = Σ_k min(M_kb, M_kv) over the
// thesis's columns b and v = min(280,41)+min(3,2)+min(14,221)+min(0,7)+min(2,0)+min(0,2)
// +min(2,12)+min(0,11)+min(4,7)+min(1,3) = 41+2+14+0+0+0+2+0+4+1 = 64.
TEST(Similarity, ThesisTable54) {
  const ConfusionMatrix plf = Thesis("plf");
  const Eigen::MatrixXd s = Similarity(plf);
  Eigen::MatrixXd expected(10, 10);
  expected << 306, 25, 64, 29, 22, 16, 26, 23, 26, 17,  //
      25, 306, 24, 18, 61, 44, 16, 21, 23, 29,          //
      64, 24, 306, 63, 37, 34, 61, 68, 57, 35,          //
      29, 18, 63, 306, 43, 35, 170, 87, 129, 38,        //
      22, 61, 37, 43, 306, 144, 49, 65, 48, 64,         //
      16, 44, 34, 35, 144, 306, 41, 62, 43, 96,         //
      26, 16, 61, 170, 49, 41, 306, 147, 142, 44,       //
      23, 21, 68, 87, 65, 62, 147, 306, 72, 65,         //
      26, 23, 57, 129, 48, 43, 142, 72, 306, 46,        //
      17, 29, 35, 38, 64, 96, 44, 65, 46, 306;
  EXPECT_TRUE(testing::MatrixNear(s, expected, 0));
  const Eigen::MatrixXd d = Dissimilarity(s);
  const int b = plf.StimulusIndex("b"), v = plf.StimulusIndex("v");
  const int z = plf.StimulusIndex("z"), zh = plf.StimulusIndex("Z");
  EXPECT_NEAR(d(b, v), 1 - 64.0 / 306.0, kFewRoundings);
  EXPECT_NEAR(d(z, zh), 1 - 147.0 / 306.0, kFewRoundings);
  EXPECT_EQ(d(b, b), 0.0);
}

TEST(RelativeTransmission, IsComputeMeasuresT) {
  for (const char* c : {"nil", "natural", "plf"}) {
    const ConfusionMatrix m = Thesis(c);
    EXPECT_EQ(*RelativeTransmission(m).value, *ComputeMeasures(m).T.value) << c;
  }
  Eigen::MatrixXd one_row(2, 2);
  one_row << 3, 1, 0, 0;
  const ConfusionMatrix single = Square({"b", "d"}, one_row);
  EXPECT_EQ(RelativeTransmission(single).reason, ComputeMeasures(single).T.reason);
  EXPECT_EQ(RelativeTransmission(Square({"b", "d"}, Eigen::MatrixXd::Zero(2, 2))).reason,
            "no trials");
}

TEST(Dissimilarity, RejectsAllZeroSimilarity) {
  EXPECT_THROW(Dissimilarity(Eigen::MatrixXd::Zero(3, 3)), core::InputError);
}

// Bootstrap: a matrix whose rows are all-correct has zero variance, so the interval is the
// point itself; on the thesis's plf matrix the 95 % interval must contain the estimate and be
// narrow (binomial SE of the rate = sqrt(.67·.33/3060) = 0.0085, so the interval is about
// ±1.96·0.0085 = ±0.017 wide) and the same seed must give the same interval.
TEST(Bootstrap, DegenerateAndThesisIntervals) {
  Eigen::MatrixXd perfect(2, 2);
  perfect << 5, 0, 0, 5;
  BootstrapOptions options;
  options.replicates = 200;
  const BootstrapIntervals p = Bootstrap(Square({"b", "d"}, perfect), options);
  EXPECT_EQ(*p.identification_rate.low, 1.0);
  EXPECT_EQ(*p.identification_rate.high, 1.0);

  options.replicates = 2000;
  const ConfusionMatrix plf = Thesis("plf");
  const BootstrapIntervals a = Bootstrap(plf, options);
  const BootstrapIntervals b = Bootstrap(plf, options);
  EXPECT_EQ(*a.identification_rate.low, *b.identification_rate.low);
  EXPECT_EQ(*a.T.high, *b.T.high);
  const double rate = 2052.0 / 3060.0;
  EXPECT_LT(*a.identification_rate.low, rate);
  EXPECT_GT(*a.identification_rate.high, rate);
  EXPECT_NEAR(*a.identification_rate.high - *a.identification_rate.low, 2 * 1.96 * 0.0085,
              kIntervalWidth);
  EXPECT_LT(*a.T.low, 0.511947973801029);
  EXPECT_GT(*a.T.high, 0.511947973801029);
}

TEST(Bootstrap, RejectsBadOptions) {
  BootstrapOptions options;
  options.replicates = 10;
  const std::string error = testing::InputErrorOf([&] { options.Check(); });
  EXPECT_NE(error.find("replicates"), std::string::npos) << error;
}

}  // namespace
}  // namespace plavis::analysis
