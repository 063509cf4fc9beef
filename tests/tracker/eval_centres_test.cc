// Tests of the sampling at the acoustic centres (tracker/eval/acoustic_centres.h) on a
// hand-written TextGrid, and of the geometric confusion trees (geometric_trees.h) on a hand
// example of the modified Hausdorff distance (eq. 4.1-4.2) and Ward's criterion.

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "corpora/labels/textgrid.h"
#include "tracker/eval/acoustic_centres.h"
#include "tracker/eval/geometric_trees.h"

namespace plavis::tracker {
namespace {

// Distances of order 20 in double: the dissimilarities up to double rounding; the Ward heights
// also go through squares and a square root (Lance-Williams).
constexpr double kDistanceRounding = 1e-14;
constexpr double kHeightRounding = 1e-12;

/// A short-format TextGrid with one tier of the given intervals (xmin xmax "text").
std::string ShortTextGrid(const std::string& tier, double xmax, const std::string& intervals,
                          int count) {
  return "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n" + std::to_string(xmax) +
         "\n<exists>\n1\n\"IntervalTier\"\n\"" + tier + "\"\n0\n" + std::to_string(xmax) + "\n" +
         std::to_string(count) + "\n" + intervals;
}

/// n frames at 50 Hz from t = 0.
Trajectory Frames(int n) {
  Trajectory t;
  t.parameters = {"jaw1"};
  for (int k = 0; k < n; ++k) {
    TrajectoryFrame f;
    f.time_s = k / 50.0;
    f.frame = k;
    f.alpha = Eigen::VectorXd::Zero(1);
    t.frames.push_back(f);
  }
  return t;
}

// [aba] + [i]: silence 0-0.1, a 0.1-0.3 (centre 0.2 → frame 10), b 0.3-0.38 (0.34 → 17),
// a 0.38-0.62 (0.5 → 25), i 0.62-0.7 (0.66 → 33), silence 0.7-0.72 (35 frames: 0 … 0.68 s).
const char* kAbai =
    "0\n0.1\n\"\"\n0.1\n0.3\n\"a\"\n0.3\n0.38\n\"b\"\n0.38\n0.62\n\"a\"\n0.62\n0.7\n\"i\"\n"
    "0.7\n0.72\n\"_\"\n";

TEST(AcousticCentres, SamplesEachPhoneAtTheFrameNearestItsCentre) {
  const corpora::TextGrid grid =
      corpora::ParseTextGrid(ShortTextGrid("phones", 0.72, kAbai, 6), "abai.TextGrid");
  const std::vector<PhoneSample> s = SampleAcousticCentres(grid, "abai.TextGrid", Frames(35));
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].phone, "a");
  EXPECT_TRUE(s[0].vowel);
  EXPECT_DOUBLE_EQ(s[0].centre_s, 0.2);
  EXPECT_EQ(s[0].frame, 10);
  EXPECT_EQ(s[1].phone, "b");
  EXPECT_FALSE(s[1].vowel);
  EXPECT_EQ(s[1].frame, 17);
  EXPECT_EQ(s[2].frame, 25);
  EXPECT_EQ(s[3].phone, "i");
  EXPECT_EQ(s[3].frame, 33);
  EXPECT_DOUBLE_EQ(s[3].start_s, 0.62);
  EXPECT_DOUBLE_EQ(s[3].end_s, 0.7);
}

std::string Error(const std::string& tier, double xmax, const std::string& intervals, int count,
                  int frames, const AcousticCentreOptions& options = {}) {
  try {
    const corpora::TextGrid grid =
        corpora::ParseTextGrid(ShortTextGrid(tier, xmax, intervals, count), "x.TextGrid");
    SampleAcousticCentres(grid, "x.TextGrid", Frames(frames), options);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(AcousticCentres, LabelsMustCoverTheVideoAndBePhonemes) {
  // 40 frames run to 0.78 s, the labels to 0.72 s: 0.06 s outside the labels is allowed (up to
  // 1 s on each side: the takes' --lead before and after their WAV), after a silence or a
  // phone alike; 100 frames (to 1.98 s, 1.26 s beyond) are not.
  EXPECT_EQ(Error("phones", 0.72, kAbai, 6, 40), "no error");
  const std::string tail = "0\n0.36\n\"a\"\n0.36\n0.72\n\"i\"\n";
  EXPECT_EQ(Error("phones", 0.72, tail, 2, 40), "no error");
  EXPECT_EQ(Error("phones", 0.72, tail, 2, 100),
            "x.TextGrid: the labels of tier 'phones' cover 0.000-0.720 s, but the video runs "
            "from 0.000 to 1.980 s (at most 1 s of the video may lie outside the labels on each "
            "side)");
  EXPECT_NE(Error("phones", 0.72, kAbai, 6, 100).find("cover 0.000-0.720 s"), std::string::npos);
  EXPECT_EQ(Error("words", 0.72, kAbai, 6, 35),
            "x.TextGrid: no interval tier 'phones' (tiers: 'words')");
  EXPECT_EQ(Error("phones", 0.72, "0\n0.36\n\"a\"\n0.36\n0.72\n\"ʃ\"\n", 2, 35),
            "x.TextGrid: tier 'phones', interval 2 (0.360-0.720 s): 'ʃ' is not a French SAMPA "
            "phoneme");
  AcousticCentreOptions words;
  words.tier = "words";
  EXPECT_EQ(Error("words", 0.72, kAbai, 6, 35, words), "no error");
  // Labels longer than the video are fine; phones beyond it are left out.
  const corpora::TextGrid grid =
      corpora::ParseTextGrid(ShortTextGrid("phones", 0.72, kAbai, 6), "abai.TextGrid");
  EXPECT_EQ(SampleAcousticCentres(grid, "abai.TextGrid", Frames(20)).size(), 2u);  // to 0.38 s
}

TEST(GeometricTrees, UseTheModifiedHausdorffDistanceAndWard) {
  // Groups (vectors in R³): a = {(0,0,0), (1,0,0), (10,0,0)}, b = {(0,1,0), (1,1,0)},
  // c = {(20,0,0)}.
  // h(a,b) = median(1, 1, √82) = 1, h(b,a) = median(1, 1) = 1 → D(a,b) = 1 (the classical
  // Hausdorff distance would be √82 = 9.06: the median ignores the outlier).
  // h(a,c) = median(20, 19, 10) = 19, h(c,a) = 10 → D(a,c) = 19.
  // h(b,c) = mean(√401, √362) (median of two), h(c,b) = √362 → D(b,c) = (√401 + √362)/2.
  const std::vector<std::string> phones = {"a", "b", "a", "c", "b", "a"};
  const std::vector<Eigen::VectorXd> postures = {
      Eigen::Vector3d(0, 0, 0),  Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0),
      Eigen::Vector3d(20, 0, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(10, 0, 0)};
  const auto tree = BuildGeometricTree(phones, postures, 2);
  ASSERT_TRUE(tree);
  const double d_bc = (std::sqrt(401.0) + std::sqrt(362.0)) / 2;
  EXPECT_EQ(tree->tree.labels, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(tree->sample_counts, (std::vector<int>{3, 2, 1}));
  EXPECT_NEAR(tree->dissimilarity(0, 1), 1, kDistanceRounding);
  EXPECT_NEAR(tree->dissimilarity(0, 2), 19, kDistanceRounding);
  EXPECT_NEAR(tree->dissimilarity(1, 2), d_bc, kDistanceRounding);
  // Ward (ward.D2): a and b merge at 1; then, by Lance-Williams on squared distances with
  // singletons, d²({a,b}, c) = (2 · 19² + 2 · d_bc² − 1²) / 3.
  ASSERT_EQ(tree->tree.height.size(), 2u);
  EXPECT_NEAR(tree->tree.height[0], 1, kHeightRounding);
  EXPECT_NEAR(tree->tree.height[1], std::sqrt((2 * 361 + 2 * d_bc * d_bc - 1) / 3),
              kHeightRounding);
  EXPECT_EQ(tree->classes, (std::vector<int>{1, 1, 2}));
  // One phoneme: no tree.
  EXPECT_FALSE(BuildGeometricTree({"a", "a"}, {postures[0], postures[2]}, 2));
}

}  // namespace
}  // namespace plavis::tracker
