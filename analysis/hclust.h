#pragma once
// Agglomerative hierarchical clustering with R's hclust conventions, tree cutting, cophenetic
// distances (thesis 5.4.2.5, eq. 5.12-5.13 give the input; 4.2.2.3 uses Ward).

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace plavis::analysis {

/// Linkage criteria, named as R's hclust `method` argument.
enum class Linkage { kSingle, kComplete, kAverage, kWardD2, kWardD, kMcQuitty, kMedian, kCentroid };

/// "single", "complete", "average", "ward.D2", "ward.D", "mcquitty", "median", "centroid";
/// throws InputError naming `option` and the accepted names otherwise.
Linkage ParseLinkage(std::string_view name, std::string_view option = "--method");
/// The R name of a linkage.
std::string LinkageName(Linkage linkage);

/// A dendrogram exactly as R's hclust returns it: n-1 merges; merge row i holds two entries,
/// negative = singleton observation (1-based), positive = the cluster formed at row (1-based);
/// height[i] is the criterion value at merge i; order is the leaf order (1-based) for plotting.
struct Dendrogram {
  std::vector<std::string> labels;
  std::vector<std::array<int, 2>> merge;
  std::vector<double> height;
  std::vector<int> order;
  Linkage linkage = Linkage::kSingle;
};

/// Clusters n ≥ 2 observations from a symmetric n×n dissimilarity matrix (diagonal ignored),
/// reproducing R's hclust (Murtagh's nearest-neighbour algorithm, the same tie-breaking: the
/// first pair in index order wins) so that merge, height and order are identical to R's.
/// ward.D2 squares the dissimilarities, applies Ward's Lance-Williams update and reports the
/// square roots, as R does. Throws InputError for non-square, asymmetric, negative or
/// non-finite input, or labels of the wrong count.
Dendrogram Cluster(const Eigen::MatrixXd& dissimilarity, std::vector<std::string> labels,
                   Linkage linkage);

/// Classes obtained by cutting the tree at `height` (R's cutree(tree, h = height)): every merge
/// with height ≤ `height` is kept. Returns a 1-based class per observation, numbered in order of
/// first appearance along the observations (as R does).
std::vector<int> CutTree(const Dendrogram& tree, double height);

/// Classes for exactly k clusters (R's cutree(tree, k = k)), 1 ≤ k ≤ n.
std::vector<int> CutTreeK(const Dendrogram& tree, int k);

/// Cophenetic distances (R's cophenetic): the height of the merge at which i and j first join.
Eigen::MatrixXd Cophenetic(const Dendrogram& tree);

/// Modified Hausdorff distance between two sets of vectors (rows of `a` and `b`, same number of
/// columns), thesis eq. 4.1-4.2: D = max(h(A,B), h(B,A)), h(U,V) = median over u of
/// min over v of ||u - v||₂ (median of an even count = mean of the two middle values, as R).
/// Throws InputError for empty sets or mismatched dimensions.
double ModifiedHausdorff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace plavis::analysis
