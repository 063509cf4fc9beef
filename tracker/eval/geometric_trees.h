#pragma once
// Geometric confusion trees (thesis 4.2.2.3, fig. 4.6): the 3D postures sampled at the acoustic
// centres, grouped by phoneme; between two groups the modified Hausdorff distance
// D = max(h(A, B), h(B, A)), h(U, V) = median_{u ∈ U} min_{v ∈ V} ‖u − v‖₂ over the 3N-vectors
// (eq. 4.1-4.2, analysis::ModifiedHausdorff); agglomeration by Ward's criterion (R's
// hclust(method = "ward.D2"), the Ward method for unsquared dissimilarities).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "analysis/hclust.h"

namespace plavis::tracker {

/// A tree over phoneme groups, with the matrix it was built from.
struct GeometricTree {
  analysis::Dendrogram tree;       ///< labels = the phonemes, in order of first appearance
  Eigen::MatrixXd dissimilarity;   ///< modified Hausdorff distances between the groups, mm
  std::vector<int> sample_counts;  ///< samples per phoneme
  std::vector<int> classes;        ///< R's cutree(k = class_count) per phoneme (1-based)
};

/// Groups `postures` (one 3N vector per sample) by `phones` (same size), computes the matrix of
/// modified Hausdorff distances and clusters it with ward.D2; `class_count` (clamped to the
/// number of groups) cuts the tree. nullopt for fewer than two distinct phonemes. Throws
/// core::InputError when the sizes differ or the postures are not all of one size.
std::optional<GeometricTree> BuildGeometricTree(const std::vector<std::string>& phones,
                                                const std::vector<Eigen::VectorXd>& postures,
                                                int class_count);

}  // namespace plavis::tracker
