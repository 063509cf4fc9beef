#include "analysis/hclust.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

using plavis::testing::kFewRoundings;
// A ward.D2 height by hand: the Lance-Williams updates and a sqrt, at heights up to 15.
constexpr double kLinkageByHand = 1e-12;
// R's modified Hausdorff distances (tests/data/hclust/hausdorff.txt), printed with 15 significant
// digits.
constexpr double kRHausdorff = 1e-12;

// ---------------------------------------------------------------------------------------------
// Fixtures written by R (tests/r/hclust_fixtures.R); see that script for the format.

struct RResult {
  Linkage linkage = Linkage::kSingle;
  std::vector<std::array<int, 2>> merge;
  std::vector<double> height;
  std::vector<int> order;
  std::vector<std::pair<int, std::vector<int>>> cutree_k;
  std::vector<std::pair<double, std::vector<int>>> cutree_h;
  bool unsorted = false;
  std::vector<std::vector<double>> coph;
};

struct RCase {
  std::string name;
  int n = 0;
  std::vector<std::string> labels;
  Eigen::MatrixXd dissimilarity;
  std::vector<RResult> results;
};

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, '\t')) fields.push_back(field);
  return fields;
}

std::vector<double> Doubles(const std::vector<std::string>& f, std::size_t from) {
  std::vector<double> out;
  for (std::size_t i = from; i < f.size(); ++i) out.push_back(std::strtod(f[i].c_str(), nullptr));
  return out;
}

std::vector<int> Ints(const std::vector<std::string>& f, std::size_t from) {
  std::vector<int> out;
  for (std::size_t i = from; i < f.size(); ++i) out.push_back(std::stoi(f[i]));
  return out;
}

RCase ReadRCase(const std::string& name) {
  RCase c;
  c.name = name;
  std::ifstream in(testing::TestData("hclust/" + name + ".txt"));
  if (!in) ADD_FAILURE() << "missing fixture hclust/" << name << ".txt";
  std::string line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = SplitTabs(line);
    const std::string& key = f[0];
    if (key == "n") {
      c.n = std::stoi(f[1]);
    } else if (key == "labels") {
      c.labels.assign(f.begin() + 1, f.end());
    } else if (key == "row") {
      rows.push_back(Doubles(f, 1));
    } else if (key == "method") {
      c.results.emplace_back();
      c.results.back().linkage = ParseLinkage(f[1]);
    } else if (key == "merge") {
      c.results.back().merge.push_back({std::stoi(f[1]), std::stoi(f[2])});
    } else if (key == "height") {
      c.results.back().height.push_back(std::strtod(f[1].c_str(), nullptr));
    } else if (key == "order") {
      c.results.back().order = Ints(f, 1);
    } else if (key == "cutree_k") {
      c.results.back().cutree_k.emplace_back(std::stoi(f[1]), Ints(f, 2));
    } else if (key == "cutree_h") {
      c.results.back().cutree_h.emplace_back(std::strtod(f[1].c_str(), nullptr), Ints(f, 2));
    } else if (key == "unsorted") {
      c.results.back().unsorted = true;
    } else if (key == "coph") {
      c.results.back().coph.push_back(Doubles(f, 1));
    } else {
      ADD_FAILURE() << name << ": unknown fixture line " << line;
    }
  }
  c.dissimilarity.resize(c.n, c.n);
  for (int i = 0; i < c.n; ++i) {
    for (int j = 0; j < c.n; ++j) c.dissimilarity(i, j) = rows.at(i).at(j);
  }
  return c;
}

std::vector<std::string> RandomCaseNames() {
  std::vector<std::string> names;
  for (int i = 1; i <= 30; ++i) {
    std::string num = std::to_string(i);
    names.push_back("random-" + std::string(num.size() < 2 ? "0" : "") + num);
  }
  return names;
}

bool RelativelyNear(double actual, double expected, double tolerance) {
  return std::abs(actual - expected) <= tolerance * std::max(std::abs(actual), std::abs(expected));
}

// Compares our dendrogram with R's: merge and order exactly, heights to 1e-12 relative.
::testing::AssertionResult SameAsR(const Dendrogram& tree, const RResult& r) {
  if (tree.merge != r.merge) {
    auto failure = ::testing::AssertionFailure() << "merge differs:";
    for (std::size_t i = 0; i < std::max(tree.merge.size(), r.merge.size()); ++i) {
      failure << "\n  row " << i + 1 << ": ours ";
      if (i < tree.merge.size()) failure << tree.merge[i][0] << " " << tree.merge[i][1];
      failure << ", R ";
      if (i < r.merge.size()) failure << r.merge[i][0] << " " << r.merge[i][1];
    }
    return failure;
  }
  if (tree.height.size() != r.height.size()) {
    return ::testing::AssertionFailure() << "height count " << tree.height.size();
  }
  for (std::size_t i = 0; i < r.height.size(); ++i) {
    if (!RelativelyNear(tree.height[i], r.height[i], 1e-12)) {
      return ::testing::AssertionFailure()
             << "height " << i + 1 << ": ours " << tree.height[i] << ", R " << r.height[i];
    }
  }
  if (tree.order != r.order) return ::testing::AssertionFailure() << "order differs";
  return ::testing::AssertionSuccess();
}

// R's own tree, to test CutTree and Cophenetic independently of Cluster.
Dendrogram RTree(const RCase& c, const RResult& r) {
  Dendrogram tree;
  tree.labels = c.labels;
  tree.merge = r.merge;
  tree.height = r.height;
  tree.order = r.order;
  tree.linkage = r.linkage;
  return tree;
}

// Runs Cluster on every method of a case; returns how many agree with R.
int CheckCaseAgainstR(const RCase& c) {
  int passed = 0;
  EXPECT_EQ(c.results.size(), 8u) << c.name;
  for (const auto& r : c.results) {
    const Dendrogram tree = Cluster(c.dissimilarity, c.labels, r.linkage);
    const auto same = SameAsR(tree, r);
    EXPECT_TRUE(same) << c.name << ", method " << LinkageName(r.linkage);
    EXPECT_EQ(tree.labels, c.labels);
    EXPECT_EQ(tree.linkage, r.linkage);
    if (same) ++passed;
  }
  return passed;
}

// ---------------------------------------------------------------------------------------------
// (1) The thesis's dissimilarities (eq. 5.12-5.13), computed in R from table 5.3.

TEST(HclustR, ThesisPlfSingleLinkageMatchesR) {
  const RCase c = ReadRCase("thesis-plf");
  ASSERT_EQ(c.n, 10);
  EXPECT_EQ(c.labels, (std::vector<std::string>{"b", "m", "v", "d", "n", "l", "z", "Z", "g", "R"}));
  const RResult& r = c.results.at(0);
  ASSERT_EQ(r.linkage, Linkage::kSingle);
  const Dendrogram tree = Cluster(c.dissimilarity, c.labels, Linkage::kSingle);
  EXPECT_TRUE(SameAsR(tree, r));
  // d and z are the closest pair: S(d,z) = 170 of max S = 306, D = 1 - 170/306 = 0.444...
  EXPECT_EQ(tree.merge[0], (std::array<int, 2>{-4, -7}));
  EXPECT_NEAR(tree.height[0], 1.0 - 170.0 / 306.0, kFewRoundings);
}

TEST(HclustR, ThesisConditionsAllMethodsMatchR) {
  for (const std::string name : {"thesis-plf", "thesis-nil", "thesis-natural"}) {
    EXPECT_EQ(CheckCaseAgainstR(ReadRCase(name)), 8) << name;
  }
}

// (2) Random symmetric matrices with many ties (small integers, squared integer Euclidean
// distances, and 1 - S/max S from small random counts), n = 2..25, all eight methods.

TEST(HclustR, RandomTiedMatricesAllMethodsMatchR) {
  int passed = 0;
  int total = 0;
  for (const auto& name : RandomCaseNames()) {
    passed += CheckCaseAgainstR(ReadRCase(name));
    total += 8;
  }
  EXPECT_EQ(total, 240);
  EXPECT_EQ(passed, total);
}

// (4) cutree and cophenetic, on R's own trees and on ours.

TEST(HclustR, CutTreeAndCopheneticMatchR) {
  std::vector<std::string> names = RandomCaseNames();
  names.insert(names.end(), {"thesis-plf", "thesis-nil", "thesis-natural"});
  int unsorted = 0;
  for (const auto& name : names) {
    const RCase c = ReadRCase(name);
    for (const auto& r : c.results) {
      SCOPED_TRACE(name + ", method " + LinkageName(r.linkage));
      const Dendrogram tree = RTree(c, r);
      ASSERT_EQ(r.cutree_k.size(), static_cast<std::size_t>(c.n));
      for (const auto& [k, classes] : r.cutree_k) EXPECT_EQ(CutTreeK(tree, k), classes) << k;
      if (r.unsorted) {
        ++unsorted;
        EXPECT_THROW(CutTree(tree, r.height[0]), core::InputError);
      } else {
        ASSERT_FALSE(r.cutree_h.empty());
        for (const auto& [h, classes] : r.cutree_h) EXPECT_EQ(CutTree(tree, h), classes) << h;
      }
      Eigen::MatrixXd coph(c.n, c.n);
      for (int i = 0; i < c.n; ++i) {
        for (int j = 0; j < c.n; ++j) coph(i, j) = r.coph.at(i).at(j);
      }
      EXPECT_TRUE(testing::MatrixNear(Cophenetic(tree), coph, 0.0));
      // Our own tree gives the same cophenetic matrix (to the heights' tolerance).
      const Dendrogram ours = Cluster(c.dissimilarity, c.labels, r.linkage);
      EXPECT_TRUE(testing::MatrixNear(Cophenetic(ours), coph, 1e-12 * coph.cwiseAbs().maxCoeff()));
    }
  }
  // median and centroid produce inversions on some of the random matrices.
  EXPECT_GT(unsorted, 0);
}

// A larger matrix (n = 120, integer entries 1..6, so ties everywhere). This measures nothing
// about speed: it checks agreement with R and the structure of the result on a bigger input.
TEST(HclustR, LargeTiedMatrixMatchesRAndIsWellFormed) {
  const RCase c = ReadRCase("large-120");
  ASSERT_EQ(c.n, 120);
  EXPECT_EQ(CheckCaseAgainstR(c), 8);
  for (const auto& r : c.results) {
    const Dendrogram tree = Cluster(c.dissimilarity, c.labels, r.linkage);
    // Every observation and every earlier merge is used exactly once.
    std::vector<int> leaf_uses(c.n + 1, 0);
    std::vector<int> row_uses(c.n, 0);
    for (std::size_t i = 0; i < tree.merge.size(); ++i) {
      for (int e : tree.merge[i]) {
        if (e < 0) {
          ++leaf_uses[-e];
        } else {
          ASSERT_LE(e, static_cast<int>(i));
          ++row_uses[e];
        }
      }
    }
    EXPECT_EQ(std::count(leaf_uses.begin() + 1, leaf_uses.end(), 1), c.n);
    EXPECT_EQ(std::count(row_uses.begin() + 1, row_uses.end() - 1, 1), c.n - 2);
    std::vector<int> sorted = tree.order;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < c.n; ++i) EXPECT_EQ(sorted[i], i + 1);
  }
}

// ---------------------------------------------------------------------------------------------
// (3) Tiny cases checked by hand.

Eigen::MatrixXd LineDistances(const std::vector<double>& x) {
  const auto n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd d(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) d(i, j) = std::abs(x[i] - x[j]);
  }
  return d;
}

const std::vector<std::string> kAbcd = {"a", "b", "c", "d"};

TEST(Cluster, FourPointsOnALineSingleLinkage) {
  // Points 0, 1, 3, 6. Nearest pair a-b (1). Then {a,b}-c = min(3, 2) = 2 < c-d = 3: c joins
  // row 1, written (-3, 1) since R lists a singleton first. Last, d at min(6, 5, 3) = 3.
  // Order: from the last row (-4, 2): d, then row 2 = (c, row 1 = (a, b)): 4 3 1 2.
  const Dendrogram t = Cluster(LineDistances({0, 1, 3, 6}), kAbcd, Linkage::kSingle);
  using Row = std::array<int, 2>;
  EXPECT_EQ(t.merge, (std::vector<Row>{{-1, -2}, {-3, 1}, {-4, 2}}));
  EXPECT_EQ(t.height, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(t.order, (std::vector<int>{4, 3, 1, 2}));
  EXPECT_EQ(t.labels, kAbcd);
  EXPECT_EQ(t.linkage, Linkage::kSingle);
}

TEST(Cluster, CompleteLinkageTieGoesToTheFirstPairInIndexOrder) {
  // Points 0, 1, 3, 6, complete linkage. After a-b (1): {a,b}-c = max(3, 2) = 3 and
  // c-d = 3 tie. The nearest-neighbour list is scanned from the lowest index, and {a,b} carries
  // index 1 < 3, so {a,b} and c merge first (-3, 1) at 3; then d at max(6, 5, 3) = 6.
  const Dendrogram t = Cluster(LineDistances({0, 1, 3, 6}), kAbcd, Linkage::kComplete);
  using Row = std::array<int, 2>;
  EXPECT_EQ(t.merge, (std::vector<Row>{{-1, -2}, {-3, 1}, {-4, 2}}));
  EXPECT_EQ(t.height, (std::vector<double>{1, 3, 6}));
  EXPECT_EQ(t.order, (std::vector<int>{4, 3, 1, 2}));
}

TEST(Cluster, AverageLinkageOnALine) {
  // Points 0, 1, 3, 6. After a-b (1): {a,b}-c = (3 + 2)/2 = 2.5 < c-d = 3 → (-3, 1) at 2.5.
  // Then {a,b}-d = (6 + 5)/2 = 5.5 and {a,b,c}-d = (2·5.5 + 1·3)/3 = 14/3.
  const Dendrogram t = Cluster(LineDistances({0, 1, 3, 6}), kAbcd, Linkage::kAverage);
  using Row = std::array<int, 2>;
  EXPECT_EQ(t.merge, (std::vector<Row>{{-1, -2}, {-3, 1}, {-4, 2}}));
  ASSERT_EQ(t.height.size(), 3u);
  EXPECT_DOUBLE_EQ(t.height[1], 2.5);
  EXPECT_DOUBLE_EQ(t.height[2], 14.0 / 3.0);
}

TEST(Cluster, TwoPairsJoinedLastAreListedInIncreasingRowOrder) {
  // Points 0, 1, 10, 12: a-b (1) first, then c-d (2) as row 2 = (-3, -4); last the two clusters,
  // written (1, 2). The ward.D2 height of joining two clusters is
  // sqrt(2 n1 n2 / (n1 + n2)) · |mean1 - mean2| = sqrt(2·2·2/4) · |11 - 0.5| = sqrt(2) · 10.5.
  const Dendrogram t = Cluster(LineDistances({0, 1, 10, 12}), kAbcd, Linkage::kWardD2);
  using Row = std::array<int, 2>;
  EXPECT_EQ(t.merge, (std::vector<Row>{{-1, -2}, {-3, -4}, {1, 2}}));
  EXPECT_DOUBLE_EQ(t.height[0], 1);
  EXPECT_DOUBLE_EQ(t.height[1], 2);
  EXPECT_NEAR(t.height[2], std::sqrt(2.0) * 10.5, kLinkageByHand);
  EXPECT_EQ(t.order, (std::vector<int>{1, 2, 3, 4}));
}

TEST(Cluster, AllEqualDissimilaritiesChainInIndexOrder) {
  // Three observations all at distance 1: 1-2 first (first pair), then 3 joins at 1.
  Eigen::MatrixXd d = Eigen::MatrixXd::Ones(3, 3);
  d.diagonal().setZero();
  for (Linkage l : {Linkage::kSingle, Linkage::kAverage, Linkage::kCentroid}) {
    const Dendrogram t = Cluster(d, {"x", "y", "z"}, l);
    using Row = std::array<int, 2>;
    EXPECT_EQ(t.merge, (std::vector<Row>{{-1, -2}, {-3, 1}})) << LinkageName(l);
    EXPECT_EQ(t.order, (std::vector<int>{3, 1, 2}));
  }
}

TEST(Cluster, UsesTheLowerTriangleAndIgnoresTheDiagonal) {
  // R's as.dist() reads the lower triangle; asymmetry within 1e-12 relative is tolerated.
  Eigen::MatrixXd d = LineDistances({0, 1, 3, 6});
  d(0, 1) += 1e-13;
  d.diagonal() << 5, -1, 7, 0;
  const Dendrogram t = Cluster(d, kAbcd, Linkage::kSingle);
  EXPECT_EQ(t.height[0], 1.0);
}

TEST(CutTree, HandCheckedOnFourPointsOnALine) {
  // Single linkage of 0, 1, 3, 6: heights 1, 2, 3.
  const Dendrogram t = Cluster(LineDistances({0, 1, 3, 6}), kAbcd, Linkage::kSingle);
  EXPECT_EQ(CutTree(t, 0.5), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(CutTree(t, 1.0), (std::vector<int>{1, 1, 2, 3}));  // a merge at exactly h is kept
  EXPECT_EQ(CutTree(t, 1.5), (std::vector<int>{1, 1, 2, 3}));
  EXPECT_EQ(CutTree(t, 2.5), (std::vector<int>{1, 1, 1, 2}));
  EXPECT_EQ(CutTree(t, 100), (std::vector<int>{1, 1, 1, 1}));
  EXPECT_EQ(CutTreeK(t, 4), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(CutTreeK(t, 2), (std::vector<int>{1, 1, 1, 2}));
  EXPECT_EQ(CutTreeK(t, 1), (std::vector<int>{1, 1, 1, 1}));
}

TEST(CutTree, NumbersClassesByFirstAppearance) {
  // Points a=10, b=0, c=11, d=1, complete linkage: a-c (1) is found first (a has the lowest
  // index), then b-d (1). With k = 3 only a-c is merged: a → 1, b → 2, c → 1, d → 3; with
  // k = 2 both pairs: a → 1, b → 2, c → 1, d → 2.
  const Dendrogram t = Cluster(LineDistances({10, 0, 11, 1}), kAbcd, Linkage::kComplete);
  using Row = std::array<int, 2>;
  EXPECT_EQ(t.merge, (std::vector<Row>{{-1, -3}, {-2, -4}, {1, 2}}));
  EXPECT_EQ(CutTreeK(t, 3), (std::vector<int>{1, 2, 1, 3}));
  EXPECT_EQ(CutTreeK(t, 2), (std::vector<int>{1, 2, 1, 2}));
}

TEST(Cophenetic, HandCheckedOnFourPointsOnALine) {
  // Single linkage of 0, 1, 3, 6: a-b meet at 1, c meets them at 2, d meets all at 3.
  const Dendrogram t = Cluster(LineDistances({0, 1, 3, 6}), kAbcd, Linkage::kSingle);
  Eigen::MatrixXd expected(4, 4);
  expected << 0, 1, 2, 3,  //
      1, 0, 2, 3,          //
      2, 2, 0, 3,          //
      3, 3, 3, 0;
  EXPECT_TRUE(testing::MatrixNear(Cophenetic(t), expected, 0.0));
}

// ---------------------------------------------------------------------------------------------
// (5) Modified Hausdorff distance.

TEST(ModifiedHausdorff, HandCheckedSmallSets) {
  // A = {(0,0), (1,0)}, B = {(0,0), (3,0), (0,4)}.
  // h(A,B): nearest distances 0 and 1 → median of an even count = (0 + 1)/2 = 0.5.
  // h(B,A): (0,0) → 0, (3,0) → 2, (0,4) → min(4, √17) = 4 → median 2.  D = max = 2.
  Eigen::MatrixXd a(2, 2);
  a << 0, 0, 1, 0;
  Eigen::MatrixXd b(3, 2);
  b << 0, 0, 3, 0, 0, 4;
  EXPECT_DOUBLE_EQ(ModifiedHausdorff(a, b), 2.0);
  EXPECT_DOUBLE_EQ(ModifiedHausdorff(b, a), 2.0);
  // 1-D: A = {0, 2, 5, 9}, B = {1, 7}. h(A,B) = median(1, 1, 2, 2) = 1.5;
  // h(B,A) = median(1, 2) = 1.5. D = 1.5.
  Eigen::MatrixXd c(4, 1);
  c << 0, 2, 5, 9;
  Eigen::MatrixXd d(2, 1);
  d << 1, 7;
  EXPECT_DOUBLE_EQ(ModifiedHausdorff(c, d), 1.5);
  EXPECT_EQ(ModifiedHausdorff(a, a), 0.0);
}

TEST(ModifiedHausdorff, MatchesR) {
  std::ifstream in(testing::TestData("hclust/hausdorff.txt"));
  ASSERT_TRUE(in);
  std::map<std::string, double> expected_by_name;
  std::string line;
  std::string name;
  Eigen::MatrixXd sets[2];
  int cases = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = SplitTabs(line);
    if (f[0] == "case") {
      name = f[1];
    } else if (f[0] == "set") {
      const int rows = std::stoi(f[2]);
      const int cols = std::stoi(f[3]);
      const auto values = Doubles(f, 4);
      ASSERT_EQ(values.size(), static_cast<std::size_t>(rows * cols));
      Eigen::MatrixXd& m = sets[f[1] == "a" ? 0 : 1];
      m.resize(rows, cols);
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) m(i, j) = values[i * cols + j];
      }
    } else if (f[0] == "hausdorff") {
      const double expected = std::strtod(f[1].c_str(), nullptr);
      EXPECT_NEAR(ModifiedHausdorff(sets[0], sets[1]), expected, kRHausdorff) << name;
      expected_by_name[name] = expected;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 7);
  // R agrees with the hand computations above.
  EXPECT_EQ(expected_by_name["hand"], 2.0);
  EXPECT_EQ(expected_by_name["one.d"], 1.5);
  EXPECT_EQ(expected_by_name["same"], 0.0);
}

// ---------------------------------------------------------------------------------------------
// (6) Errors.

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(Cluster, RejectsBadDissimilarities) {
  const Eigen::MatrixXd good = LineDistances({0, 1, 3});
  const std::vector<std::string> abc = {"a", "b", "c"};
  EXPECT_NE(MessageOf([&] {
              Cluster(Eigen::MatrixXd::Zero(2, 3), {"a", "b"}, Linkage::kSingle);
            }).find("square"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] {
              Cluster(Eigen::MatrixXd::Zero(1, 1), {"a"}, Linkage::kSingle);
            }).find("at least 2"),
            std::string::npos);
  EXPECT_THROW(Cluster(Eigen::MatrixXd(0, 0), {}, Linkage::kSingle), core::InputError);

  Eigen::MatrixXd asym = good;
  asym(0, 2) = 2.5;
  EXPECT_NE(MessageOf([&] { Cluster(asym, abc, Linkage::kSingle); }).find("symmetric"),
            std::string::npos);
  asym(0, 2) = 3 + 1e-9;
  EXPECT_THROW(Cluster(asym, abc, Linkage::kAverage), core::InputError);

  Eigen::MatrixXd negative = good;
  negative(1, 2) = negative(2, 1) = -0.5;
  EXPECT_NE(MessageOf([&] { Cluster(negative, abc, Linkage::kSingle); }).find("non-negative"),
            std::string::npos);

  Eigen::MatrixXd nan = good;
  nan(0, 1) = nan(1, 0) = std::nan("");
  EXPECT_NE(MessageOf([&] { Cluster(nan, abc, Linkage::kSingle); }).find("finite"),
            std::string::npos);
  Eigen::MatrixXd inf = good;
  inf(0, 1) = inf(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Cluster(inf, abc, Linkage::kComplete), core::InputError);
  Eigen::MatrixXd huge = good;
  huge(0, 1) = huge(1, 0) = 1e200;  // its square overflows R's 1e300 "infinity" for ward.D2
  EXPECT_THROW(Cluster(huge, abc, Linkage::kWardD2), core::InputError);
  EXPECT_NO_THROW(Cluster(huge, abc, Linkage::kSingle));

  const std::string labels = MessageOf([&] { Cluster(good, {"a", "b"}, Linkage::kSingle); });
  EXPECT_NE(labels.find("3 labels"), std::string::npos) << labels;
  EXPECT_NE(labels.find("got 2"), std::string::npos) << labels;
}

TEST(Linkage, ParsesRNamesAndListsThemOnError) {
  for (const char* name :
       {"single", "complete", "average", "ward.D2", "ward.D", "mcquitty", "median", "centroid"}) {
    EXPECT_EQ(LinkageName(ParseLinkage(name)), name);
  }
  EXPECT_EQ(ParseLinkage("ward.D2"), Linkage::kWardD2);
  const std::string message = MessageOf([] { ParseLinkage("ward", "--linkage"); });
  EXPECT_NE(message.find("--linkage"), std::string::npos) << message;
  EXPECT_NE(message.find("'ward'"), std::string::npos) << message;
  EXPECT_NE(message.find("single, complete, average, ward.D2, ward.D, mcquitty, median, centroid"),
            std::string::npos)
      << message;
  EXPECT_THROW(ParseLinkage("Single"), core::InputError);  // exact names, no partial matching
  EXPECT_THROW(ParseLinkage("av"), core::InputError);
}

TEST(CutTree, RejectsBadArguments) {
  const Dendrogram t = Cluster(LineDistances({0, 1, 3, 6}), kAbcd, Linkage::kSingle);
  EXPECT_NE(MessageOf([&] { CutTreeK(t, 0); }).find("between 1 and 4"), std::string::npos);
  EXPECT_THROW(CutTreeK(t, 5), core::InputError);
  // R's cutree(h = Inf) would return singletons; we refuse non-finite heights.
  EXPECT_THROW(CutTree(t, std::numeric_limits<double>::infinity()), core::InputError);
  EXPECT_THROW(CutTree(t, std::nan("")), core::InputError);
  Dendrogram inverted = t;
  inverted.height = {1, 3, 2};
  EXPECT_NE(MessageOf([&] { CutTree(inverted, 2.5); }).find("not sorted"), std::string::npos);
  EXPECT_NO_THROW(CutTreeK(inverted, 2));
  Dendrogram broken = t;
  broken.merge[1] = {-3, 2};  // refers to a merge that has not happened yet
  EXPECT_THROW(CutTreeK(broken, 2), core::InputError);
  EXPECT_THROW(Cophenetic(broken), core::InputError);
  EXPECT_THROW(Cophenetic(Dendrogram{}), core::InputError);
}

TEST(ModifiedHausdorff, RejectsEmptyOrMismatchedSets) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 0, 1, 1;
  EXPECT_NE(MessageOf([&] { ModifiedHausdorff(a, Eigen::MatrixXd(0, 2)); }).find("at least one"),
            std::string::npos);
  EXPECT_THROW(ModifiedHausdorff(Eigen::MatrixXd(0, 2), a), core::InputError);
  EXPECT_NE(
      MessageOf([&] { ModifiedHausdorff(a, Eigen::MatrixXd::Zero(2, 3)); }).find("same dimension"),
      std::string::npos);
}

}  // namespace
}  // namespace plavis::analysis
