#include "tracker/eval/geometric_trees.h"

#include <algorithm>

#include "core/error.h"

namespace plavis::tracker {

std::optional<GeometricTree> BuildGeometricTree(const std::vector<std::string>& phones,
                                                const std::vector<Eigen::VectorXd>& postures,
                                                int class_count) {
  if (phones.size() != postures.size()) {
    throw core::InputError("BuildGeometricTree: as many phones as postures are expected");
  }
  std::vector<std::string> labels;
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < phones.size(); ++i) {
    if (postures[i].size() != postures.front().size()) {
      throw core::InputError("BuildGeometricTree: postures of different sizes");
    }
    const auto it = std::find(labels.begin(), labels.end(), phones[i]);
    if (it == labels.end()) {
      labels.push_back(phones[i]);
      members.push_back({i});
    } else {
      members[static_cast<std::size_t>(it - labels.begin())].push_back(i);
    }
  }
  const int groups = static_cast<int>(labels.size());
  if (groups < 2) return std::nullopt;
  std::vector<Eigen::MatrixXd> sets;
  GeometricTree result;
  for (const auto& m : members) {
    Eigen::MatrixXd set(static_cast<Eigen::Index>(m.size()), postures.front().size());
    for (std::size_t r = 0; r < m.size(); ++r) {
      set.row(static_cast<Eigen::Index>(r)) = postures[m[r]].transpose();
    }
    sets.push_back(std::move(set));
    result.sample_counts.push_back(static_cast<int>(m.size()));
  }
  result.dissimilarity = Eigen::MatrixXd::Zero(groups, groups);
  for (int i = 0; i < groups; ++i) {
    for (int j = i + 1; j < groups; ++j) {
      const double d = analysis::ModifiedHausdorff(sets[static_cast<std::size_t>(i)],
                                                   sets[static_cast<std::size_t>(j)]);
      result.dissimilarity(i, j) = result.dissimilarity(j, i) = d;
    }
  }
  result.tree = analysis::Cluster(result.dissimilarity, labels, analysis::Linkage::kWardD2);
  result.classes = analysis::CutTreeK(result.tree, std::clamp(class_count, 1, groups));
  return result;
}

}  // namespace plavis::tracker
