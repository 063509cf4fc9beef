#include "analysis/hclust.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

#include "analysis/number_text.h"
#include "analysis/order_statistics.h"
#include "core/error.h"

namespace plavis::analysis {
namespace {

struct LinkageInfo {
  Linkage linkage;
  const char* name;
};
constexpr std::array<LinkageInfo, 8> kLinkages = {{
    {Linkage::kSingle, "single"},
    {Linkage::kComplete, "complete"},
    {Linkage::kAverage, "average"},
    {Linkage::kWardD2, "ward.D2"},
    {Linkage::kWardD, "ward.D"},
    {Linkage::kMcQuitty, "mcquitty"},
    {Linkage::kMedian, "median"},
    {Linkage::kCentroid, "centroid"},
}};

// R's hclust.f uses 1e300 as "no neighbour yet"; values at or above it are not handled by R.
constexpr double kRInfinity = 1e300;

// Strict upper triangle of an n×n matrix, row by row: the pair (i, j), i < j, 0-based. This is
// also the order of R's dist vector (its lower triangle, column by column).
class PackedTriangle {
 public:
  explicit PackedTriangle(int n)
      : n_(n), values_(static_cast<std::size_t>(n) * static_cast<std::size_t>(n - 1) / 2) {}
  double& operator()(int i, int j) { return values_[Index(i, j)]; }
  double operator()(int i, int j) const { return values_[Index(i, j)]; }
  std::vector<double>& values() { return values_; }

 private:
  std::size_t Index(int i, int j) const {
    if (i > j) std::swap(i, j);
    const auto a = static_cast<std::size_t>(i);
    const auto n = static_cast<std::size_t>(n_);
    return a * n - a * (a + 1) / 2 + static_cast<std::size_t>(j - i - 1);
  }
  int n_;
  std::vector<double> values_;
};

void CheckDissimilarity(const Eigen::MatrixXd& d, std::size_t label_count) {
  if (d.rows() != d.cols()) {
    throw core::InputError(
        "hierarchical clustering: the dissimilarity matrix must be square, got " +
        std::to_string(d.rows()) + "x" + std::to_string(d.cols()));
  }
  const Eigen::Index n = d.rows();
  if (n < 2) {
    throw core::InputError(
        "hierarchical clustering: need at least 2 observations to cluster, got " +
        std::to_string(n));
  }
  if (label_count != static_cast<std::size_t>(n)) {
    throw core::InputError("hierarchical clustering: expected " + std::to_string(n) +
                           " labels (one per row of the dissimilarity matrix), got " +
                           std::to_string(label_count));
  }
  double scale = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i == j) continue;  // the diagonal is ignored
      const double v = d(i, j);
      if (!std::isfinite(v)) {
        throw core::InputError("hierarchical clustering: dissimilarity (" + std::to_string(i + 1) +
                               "," + std::to_string(j + 1) + ") must be finite, got " +
                               RoundTripText(v));
      }
      if (v < 0) {
        throw core::InputError("hierarchical clustering: dissimilarity (" + std::to_string(i + 1) +
                               "," + std::to_string(j + 1) + ") must be non-negative, got " +
                               RoundTripText(v));
      }
      scale = std::max(scale, v);
    }
  }
  const double tolerance = 1e-12 * scale;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (std::abs(d(i, j) - d(j, i)) > tolerance) {
        throw core::InputError(
            "hierarchical clustering: the dissimilarity matrix must be "
            "symmetric, but (" +
            std::to_string(i + 1) + "," + std::to_string(j + 1) + ") = " + RoundTripText(d(i, j)) +
            " and (" + std::to_string(j + 1) + "," + std::to_string(i + 1) +
            ") = " + RoundTripText(d(j, i)));
      }
    }
  }
}

// Lance-Williams update of the dissimilarity between cluster k and the union of clusters i and j
// (sizes mi, mj, mk; current dissimilarities dik, djk, dij). The expressions keep hclust.f's
// order of floating-point operations so that ties are broken on the same bits as in R.
double LanceWilliams(Linkage linkage, double dik, double djk, double dij, double mi, double mj,
                     double mk) {
  switch (linkage) {
    case Linkage::kWardD:
    case Linkage::kWardD2:
      return ((mi + mk) * dik + (mj + mk) * djk - mk * dij) / (mi + mj + mk);
    case Linkage::kSingle:
      return std::min(dik, djk);
    case Linkage::kComplete:
      return std::max(dik, djk);
    case Linkage::kAverage:
      return (mi * dik + mj * djk) / (mi + mj);
    case Linkage::kMcQuitty:
      return (dik + djk) / 2;
    case Linkage::kMedian:
      return ((dik + djk) - dij / 2) / 2;
    case Linkage::kCentroid:
      return (mi * dik + mj * djk - mi * mj * dij / (mi + mj)) / (mi + mj);
  }
  return dik;  // unreachable
}

// The merge sequence as R's hclust.f leaves it: at step s, clusters a[s] < b[s] (each named by
// its smallest observation, 0-based) were joined at height[s].
struct RawMerges {
  std::vector<int> a;
  std::vector<int> b;
  std::vector<double> height;
};

// Murtagh's nearest-neighbour-list algorithm. nn[i] is the nearest neighbour of i among the
// active j > i only (first one in index order on ties, since comparisons are strict), and the
// pair merged at each step is the first i (in index order) with the smallest nn distance. As in
// hclust.f, `im`, `jm` and `jj` keep their previous values when a search finds nothing.
RawMerges NearestNeighbourClustering(PackedTriangle diss, int n, Linkage linkage) {
  std::vector<double> members(n, 1.0);
  std::vector<char> active(n, 1);
  std::vector<int> nn(n, -1);
  std::vector<double> nn_diss(n, kRInfinity);
  int im = -1;
  int jm = -1;
  int jj = -1;

  for (int i = 0; i + 1 < n; ++i) {
    double best = kRInfinity;
    for (int j = i + 1; j < n; ++j) {
      if (diss(i, j) < best) {
        best = diss(i, j);
        jm = j;
      }
    }
    nn[i] = jm;
    nn_diss[i] = best;
  }

  RawMerges out;
  for (int step = 0; step + 1 < n; ++step) {
    double best = kRInfinity;
    bool found = false;
    for (int i = 0; i + 1 < n; ++i) {
      if (active[i] && nn_diss[i] < best) {
        best = nn_diss[i];
        im = i;
        jm = nn[i];
        found = true;
      }
    }
    if (!found) {
      // R would go on with a stale pair; refuse instead of producing garbage.
      throw core::InputError(
          "hierarchical clustering: the dissimilarities grew beyond 1e300 during the " +
          LinkageName(linkage) + " updates, which R's hclust cannot handle");
    }
    const int i2 = std::min(im, jm);
    const int j2 = std::max(im, jm);
    out.a.push_back(i2);
    out.b.push_back(j2);
    out.height.push_back(linkage == Linkage::kWardD2 ? std::sqrt(best) : best);
    active[j2] = 0;

    // Dissimilarities of every other active cluster to the new cluster i2 ∪ j2.
    const double dij = diss(i2, j2);
    best = kRInfinity;
    for (int k = 0; k < n; ++k) {
      if (!active[k] || k == i2) continue;
      const double updated = LanceWilliams(linkage, diss(i2, k), diss(j2, k), dij, members[i2],
                                           members[j2], members[k]);
      diss(i2, k) = updated;
      if (i2 < k) {
        if (updated < best) {
          best = updated;
          jj = k;
        }
      } else if (updated < nn_diss[k]) {
        // Needed by the non-monotone methods (median, centroid): i2 may become k's neighbour.
        nn_diss[k] = updated;
        nn[k] = i2;
      }
    }
    members[i2] += members[j2];
    nn_diss[i2] = best;
    nn[i2] = jj;

    // Whoever had i2 or j2 as nearest neighbour searches again.
    for (int i = 0; i + 1 < n; ++i) {
      if (!active[i] || (nn[i] != i2 && nn[i] != j2)) continue;
      double nearest = kRInfinity;
      for (int j = i + 1; j < n; ++j) {
        if (active[j] && diss(i, j) < nearest) {
          nearest = diss(i, j);
          jj = j;
        }
      }
      nn[i] = jj;
      nn_diss[i] = nearest;
    }
  }
  return out;
}

// Checks that `tree` is a well-formed dendrogram (merge rows refer to observations or to earlier
// rows, each exactly once); returns n.
int CheckTree(const Dendrogram& tree, std::string_view what) {
  const auto rows = tree.merge.size();
  if (rows < 1) throw core::InputError(std::string(what) + ": the tree has no merges");
  if (tree.height.size() != rows) {
    throw core::InputError(std::string(what) + ": the tree has " + std::to_string(rows) +
                           " merges but " + std::to_string(tree.height.size()) + " heights");
  }
  const int n = static_cast<int>(rows) + 1;
  std::vector<char> used_leaf(n + 1, 0);
  std::vector<char> used_row(n, 0);
  for (std::size_t r = 0; r < rows; ++r) {
    for (int e : tree.merge[r]) {
      const bool leaf_ok = e < 0 && -e <= n && !used_leaf[-e];
      const bool row_ok = e > 0 && static_cast<std::size_t>(e) <= r && !used_row[e];
      if (!leaf_ok && !row_ok) {
        throw core::InputError(std::string(what) + ": invalid merge entry " + std::to_string(e) +
                               " in row " + std::to_string(r + 1) + " of the tree");
      }
      if (e < 0) {
        used_leaf[-e] = 1;
      } else {
        used_row[e] = 1;
      }
    }
  }
  return n;
}

// Observations (0-based) under every merge row.
std::vector<std::vector<int>> MembersOfRows(const Dendrogram& tree) {
  std::vector<std::vector<int>> members(tree.merge.size());
  for (std::size_t r = 0; r < tree.merge.size(); ++r) {
    for (int e : tree.merge[r]) {
      if (e < 0) {
        members[r].push_back(-e - 1);
      } else {
        const auto& sub = members[e - 1];
        members[r].insert(members[r].end(), sub.begin(), sub.end());
      }
    }
  }
  return members;
}

// h(U, V): median over the rows u of U of the distance from u to the nearest row of V.
double DirectedHausdorff(const Eigen::MatrixXd& u, const Eigen::MatrixXd& v) {
  std::vector<double> nearest(static_cast<std::size_t>(u.rows()));
  for (Eigen::Index i = 0; i < u.rows(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < v.rows(); ++j) {
      best = std::min(best, (u.row(i) - v.row(j)).norm());
    }
    nearest[static_cast<std::size_t>(i)] = best;
  }
  return Median(std::move(nearest));
}

}  // namespace

Linkage ParseLinkage(std::string_view name, std::string_view option) {
  for (const auto& info : kLinkages) {
    if (name == info.name) return info.linkage;
  }
  std::string accepted;
  for (const auto& info : kLinkages) {
    if (!accepted.empty()) accepted += ", ";
    accepted += info.name;
  }
  throw core::InputError(std::string(option) + ": unknown linkage method '" + std::string(name) +
                         "'; expected one of " + accepted);
}

std::string LinkageName(Linkage linkage) {
  for (const auto& info : kLinkages) {
    if (info.linkage == linkage) return info.name;
  }
  return "unknown";
}

Dendrogram Cluster(const Eigen::MatrixXd& dissimilarity, std::vector<std::string> labels,
                   Linkage linkage) {
  CheckDissimilarity(dissimilarity, labels.size());
  const int n = static_cast<int>(dissimilarity.rows());

  // R's as.dist() keeps the lower triangle: the pair (i, j), i < j, is element (j, i).
  PackedTriangle diss(n);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) diss(i, j) = dissimilarity(j, i);
  }
  if (linkage == Linkage::kWardD2) {
    for (double& v : diss.values()) v = v * v;  // Ward's update works on squared distances
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (!(diss(i, j) < kRInfinity)) {
        throw core::InputError("hierarchical clustering: dissimilarity (" + std::to_string(j + 1) +
                               "," + std::to_string(i + 1) +
                               ") = " + RoundTripText(dissimilarity(j, i)) + " is too large" +
                               (linkage == Linkage::kWardD2 ? " (its square must stay below 1e300)"
                                                            : " (must be below 1e300)"));
      }
    }
  }

  const RawMerges raw = NearestNeighbourClustering(std::move(diss), n, linkage);

  Dendrogram tree;
  tree.labels = std::move(labels);
  tree.linkage = linkage;
  tree.height = raw.height;

  // R's merge convention: -(observation) for a singleton, the 1-based row number for a cluster
  // formed earlier; a singleton comes first, two clusters in increasing order, two singletons
  // as (smaller observation, larger observation).
  std::vector<int> node(n);
  for (int i = 0; i < n; ++i) node[i] = -(i + 1);
  for (std::size_t s = 0; s < raw.a.size(); ++s) {
    int left = node[raw.a[s]];
    int right = node[raw.b[s]];
    if (left > 0 && right < 0) std::swap(left, right);
    if (left > 0 && right > 0 && left > right) std::swap(left, right);
    tree.merge.push_back({left, right});
    node[raw.a[s]] = static_cast<int>(s) + 1;
  }

  // Leaf order: depth-first, left (first merge entry) before right, from the last merge.
  tree.order.reserve(n);
  std::vector<int> stack = {n - 1};
  while (!stack.empty()) {
    const int e = stack.back();
    stack.pop_back();
    if (e < 0) {
      tree.order.push_back(-e);
    } else {
      const auto& row = tree.merge[static_cast<std::size_t>(e) - 1];
      stack.push_back(row[1]);
      stack.push_back(row[0]);
    }
  }
  return tree;
}

std::vector<int> CutTreeK(const Dendrogram& tree, int k) {
  const int n = CheckTree(tree, "cutree");
  if (k < 1 || k > n) {
    throw core::InputError("cutree: the number of clusters k must be between 1 and " +
                           std::to_string(n) + ", got " + std::to_string(k));
  }
  // Group of every observation after the first n - k merges: the 1-based row of the last merge
  // that absorbed it, or 0 while it is alone.
  std::vector<int> group(n, 0);
  const auto members = MembersOfRows(tree);
  for (int r = 0; r < n - k; ++r) {
    for (int obs : members[r]) group[obs] = r + 1;
  }
  std::vector<int> classes(n);
  std::vector<int> class_of_group(n, 0);
  int next = 0;
  for (int i = 0; i < n; ++i) {
    if (group[i] == 0) {
      classes[i] = ++next;
    } else {
      if (class_of_group[group[i]] == 0) class_of_group[group[i]] = ++next;
      classes[i] = class_of_group[group[i]];
    }
  }
  return classes;
}

std::vector<int> CutTree(const Dendrogram& tree, double height) {
  const int n = CheckTree(tree, "cutree");
  if (!std::isfinite(height)) {
    // R's cutree(h = Inf) returns n singletons; refuse rather than copy that quirk.
    throw core::InputError("cutree: the cut height must be finite, got " + RoundTripText(height));
  }
  for (std::size_t r = 1; r < tree.height.size(); ++r) {
    if (tree.height[r] < tree.height[r - 1]) {
      throw core::InputError("cutree: the tree's merge heights are not sorted increasingly (" +
                             LinkageName(tree.linkage) +
                             " linkage produced an inversion); cut by a number of clusters "
                             "instead");
    }
  }
  // As R: k = n + 1 - (index of the first merge higher than `height`, with +Inf appended).
  int kept = 0;
  while (kept < n - 1 && !(tree.height[static_cast<std::size_t>(kept)] > height)) ++kept;
  return CutTreeK(tree, n - kept);
}

Eigen::MatrixXd Cophenetic(const Dendrogram& tree) {
  const int n = CheckTree(tree, "cophenetic");
  const auto members = MembersOfRows(tree);
  const auto side = [&](int e) {
    return e < 0 ? std::vector<int>{-e - 1} : members[static_cast<std::size_t>(e) - 1];
  };
  // Observations i and j first meet at the merge that joins their two sides.
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t r = 0; r < tree.merge.size(); ++r) {
    for (int i : side(tree.merge[r][0])) {
      for (int j : side(tree.merge[r][1])) {
        out(i, j) = tree.height[r];
        out(j, i) = tree.height[r];
      }
    }
  }
  return out;
}

double ModifiedHausdorff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() == 0 || b.rows() == 0) {
    throw core::InputError(
        "modified Hausdorff distance: both sets must hold at least one "
        "vector, got " +
        std::to_string(a.rows()) + " and " + std::to_string(b.rows()));
  }
  if (a.cols() != b.cols()) {
    throw core::InputError(
        "modified Hausdorff distance: the vectors of both sets must have the "
        "same dimension, got " +
        std::to_string(a.cols()) + " and " + std::to_string(b.cols()));
  }
  if (!a.allFinite() || !b.allFinite()) {
    throw core::InputError("modified Hausdorff distance: the vectors must be finite");
  }
  return std::max(DirectedHausdorff(a, b), DirectedHausdorff(b, a));
}

}  // namespace plavis::analysis
