// The participant (cluster) bootstrap: closed-form cases, and a naive reference that redraws
// the same participants (the documented draws, DrawParticipants replicate after replicate),
// sums their matrices with Eigen, takes rate and T from ComputeMeasures and R's type-7
// percentiles: another algorithm than the vectorised sums of bootstrap.cc, on the same draws.
#include "analysis/bootstrap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analysis/measures.h"
#include "core/error.h"
#include "core/random.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

using plavis::testing::kFewRoundings;
// The same measures of the same resampled counts, summed in another order (or over a matrix scaled
// by the participants).
constexpr double kSameMeasuresOtherSums = 1e-12;

const std::vector<std::string> kLabels = {"b", "d", "g"};

/// Data of participants given as one 3 × 3 matrix per group each.
ClusteredCounts Data(const std::vector<std::vector<Eigen::Matrix3d>>& participants) {
  ClusteredCounts data;
  data.stimuli = data.responses = kLabels;
  data.groups = participants.empty() ? 0 : participants[0].size();
  std::vector<std::uint32_t> scratch(data.groups * 9, 0), touched;
  for (const auto& groups : participants) {
    for (std::size_t g = 0; g < groups.size(); ++g) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          if (groups[g](i, j) == 0) continue;
          const auto cell = static_cast<std::uint32_t>(g * 9 + i * 3 + j);
          scratch[cell] = static_cast<std::uint32_t>(groups[g](i, j));
          touched.push_back(cell);
        }
      }
    }
    data.AddParticipant(scratch, touched);
  }
  return data;
}

double Type7(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = (v.size() - 1) * q;
  const auto lo = static_cast<std::size_t>(h);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - lo) * (v[hi] - v[lo]);
}

/// The naive participant bootstrap of group g.
BootstrapIntervals Naive(const std::vector<std::vector<Eigen::Matrix3d>>& participants,
                         std::size_t g, const BootstrapOptions& options) {
  core::Rng rng(options.seed);
  std::vector<std::vector<Eigen::Matrix3d>> draws;
  std::vector<double> rates, ts;
  const std::size_t n = participants.size();
  for (int b = 0; b < options.replicates; ++b) {
    std::vector<std::uint32_t> counts(n, 0);
    DrawParticipants(rng, static_cast<std::uint32_t>(n), counts.data());
    ConfusionMatrix m = ConfusionMatrix::Zero(kLabels, kLabels);
    for (std::size_t p = 0; p < n; ++p) m.counts += counts[p] * participants[p][g];
    if (m.Total() == 0) continue;
    const MatrixMeasures measures = ComputeMeasures(m);
    rates.push_back(*measures.identification_rate.value);
    if (measures.T.value) ts.push_back(*measures.T.value);
  }
  BootstrapIntervals out;
  const double alpha = (1 - options.level) / 2;
  out.identification_rate = {Type7(rates, alpha), Type7(rates, 1 - alpha)};
  out.T = {Type7(ts, alpha), Type7(ts, 1 - alpha)};
  return out;
}

Eigen::Matrix3d M(double b0, double b1, double b2, double d0, double d1, double d2, double g0,
                  double g1, double g2) {
  Eigen::Matrix3d m;
  m << b0, b1, b2, d0, d1, d2, g0, g1, g2;
  return m;
}

TEST(ParticipantBootstrap, SameAsRedrawingParticipantsOneByOne) {
  // Five participants, two groups (say two SNRs); participant 4 has no trial in group 1.
  const std::vector<std::vector<Eigen::Matrix3d>> participants = {
      {M(5, 1, 0, 0, 4, 2, 1, 1, 4), M(2, 2, 2, 1, 3, 2, 0, 2, 4)},
      {M(6, 0, 0, 1, 5, 0, 0, 0, 6), M(3, 3, 0, 2, 2, 2, 1, 1, 4)},
      {M(2, 2, 2, 3, 3, 0, 2, 2, 2), M(1, 4, 1, 4, 1, 1, 2, 2, 2)},
      {M(4, 1, 1, 1, 4, 1, 1, 1, 4), M(0, 0, 0, 0, 0, 0, 0, 0, 0)},
      {M(3, 3, 0, 0, 6, 0, 3, 0, 3), M(5, 0, 1, 0, 5, 1, 1, 0, 5)}};
  BootstrapOptions options;
  options.replicates = 300;  // not a multiple of the 64 replicates computed together
  options.seed = 17;
  const ParticipantBootstrapResult r = ParticipantBootstrap(Data(participants), options);
  ASSERT_EQ(r.intervals.size(), 2u);
  EXPECT_EQ(r.participants_in_group, (std::vector<std::size_t>{5, 4}));
  for (std::size_t g = 0; g < 2; ++g) {
    const BootstrapIntervals naive = Naive(participants, g, options);
    EXPECT_NEAR(*r.intervals[g].identification_rate.low, *naive.identification_rate.low,
                kSameMeasuresOtherSums);
    EXPECT_NEAR(*r.intervals[g].identification_rate.high, *naive.identification_rate.high,
                kSameMeasuresOtherSums);
    EXPECT_NEAR(*r.intervals[g].T.low, *naive.T.low, kSameMeasuresOtherSums);
    EXPECT_NEAR(*r.intervals[g].T.high, *naive.T.high, kSameMeasuresOtherSums);
  }
}

TEST(ParticipantBootstrap, ExactSumsBeyondFloatPrecision) {
  // Odd counts of millions: a replicate's cells pass 2^24, where floats skip odd integers, so
  // the sums must be kept in double.
  const std::vector<std::vector<Eigen::Matrix3d>> participants = {
      {M(7000001, 1000003, 0, 0, 6000007, 2000009, 0, 0, 0)},
      {M(1000011, 7000013, 0, 1000017, 2000019, 6000021, 0, 0, 0)},
      {M(6000023, 2000027, 1000029, 2000031, 7000033, 1000037, 0, 0, 0)}};
  BootstrapOptions options;
  options.replicates = 200;
  const ParticipantBootstrapResult r = ParticipantBootstrap(Data(participants), options);
  const BootstrapIntervals naive = Naive(participants, 0, options);
  EXPECT_NEAR(*r.intervals[0].identification_rate.low, *naive.identification_rate.low,
              kSameMeasuresOtherSums);
  EXPECT_NEAR(*r.intervals[0].T.high, *naive.T.high, kSameMeasuresOtherSums);
}

TEST(ParticipantBootstrap, ClosedFormCases) {
  BootstrapOptions options;
  // Identical participants: every replicate is P copies of one matrix, rate and T unchanged.
  const Eigen::Matrix3d same = M(5, 1, 0, 0, 4, 2, 1, 1, 4);
  ConfusionMatrix one = ConfusionMatrix::Zero(kLabels, kLabels);
  one.counts = same;
  const MatrixMeasures point = ComputeMeasures(one);
  const auto r = ParticipantBootstrap(Data({{same}, {same}, {same}}), options);
  EXPECT_NEAR(*r.intervals[0].identification_rate.low, 13.0 / 18, kFewRoundings);
  EXPECT_NEAR(*r.intervals[0].identification_rate.high, 13.0 / 18, kFewRoundings);
  EXPECT_NEAR(*r.intervals[0].T.low, *point.T.value, kSameMeasuresOtherSums);
  EXPECT_NEAR(*r.intervals[0].T.high, *point.T.value, kSameMeasuresOtherSums);
  // Two participants, one always right and one always wrong: a replicate draws (2, 0), (1, 1)
  // or (0, 2) of them with probabilities ¼, ½, ¼, so its rate is 1, ½ or 0; the 2.5 % and
  // 97.5 % percentiles of 2000 replicates are 0 and 1 (each extreme ~500 times).
  const auto two = ParticipantBootstrap(
      Data({{M(3, 0, 0, 0, 3, 0, 0, 0, 0)}, {M(0, 3, 0, 3, 0, 0, 0, 0, 0)}}), options);
  EXPECT_EQ(*two.intervals[0].identification_rate.low, 0.0);
  EXPECT_EQ(*two.intervals[0].identification_rate.high, 1.0);
  // A group with a single participant's trials has no interval.
  const auto single = ParticipantBootstrap(
      Data({{M(3, 0, 0, 0, 3, 0, 0, 0, 0)}, {M(0, 0, 0, 0, 0, 0, 0, 0, 0)}}), options);
  EXPECT_EQ(single.participants_in_group[0], 1u);
  EXPECT_FALSE(single.intervals[0].identification_rate.low);
}

TEST(DrawParticipants, TwoUniformDrawsPerOutputWithLemiresRejection) {
  // Re-derived by hand from the generator's outputs: index = (half × n) >> 32, a half rejected
  // when (half × n) mod 2^32 < 2^32 mod n.
  core::Rng reference(99);
  std::vector<std::uint32_t> expected(7, 0);
  const std::uint64_t threshold = (std::uint64_t{1} << 32) % 7;
  for (int k = 0; k < 7;) {
    const std::uint64_t bits = reference();
    for (const std::uint64_t half : {bits & 0xFFFFFFFFu, bits >> 32}) {
      if (k == 7) break;
      const std::uint64_t m = half * 7;
      if ((m & 0xFFFFFFFFu) < threshold) continue;
      ++expected[m >> 32];
      ++k;
    }
  }
  core::Rng rng(99);
  std::vector<std::uint32_t> counts(7, 0);
  DrawParticipants(rng, 7, counts.data());
  EXPECT_EQ(counts, expected);
  // Uniform on average: 700,000 draws of 7 indices, each count within 5 sd of 100,000.
  std::vector<std::uint32_t> many(7, 0);
  for (int r = 0; r < 100000; ++r) DrawParticipants(rng, 7, many.data());
  for (const auto c : many) EXPECT_NEAR(c, 100000.0, 5 * std::sqrt(700000 * (1.0 / 7) * (6.0 / 7)));
}

TEST(BootstrapUnit, Names) {
  EXPECT_EQ(ParseBootstrapUnit("trial", "--bootstrap-unit"), BootstrapUnit::kTrial);
  EXPECT_STREQ(BootstrapUnitName(BootstrapUnit::kParticipant), "participant");
  EXPECT_THROW(ParseBootstrapUnit("subject", "--bootstrap-unit"), core::InputError);
}

}  // namespace
}  // namespace plavis::analysis
