#include "tracker/eval/lip_descriptors.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "tracker/model/point_groups.h"

namespace plavis::tracker {
namespace {

/// The point of `model` among those accepted by `keep` that minimises `score`, or −1.
template <typename Keep, typename Score>
int BestPoint(const ShapeModel& model, const Eigen::Matrix3Xd& mean, Keep keep, Score score) {
  int best = -1;
  double best_score = std::numeric_limits<double>::infinity();
  for (int i = 0; i < model.point_count(); ++i) {
    if (!keep(model.points()[static_cast<std::size_t>(i)])) continue;
    const double s = score(mean.col(i));
    if (s < best_score) {
      best = i;
      best_score = s;
    }
  }
  return best;
}

}  // namespace

LipLandmarks FindLipLandmarks(const ShapeModel& model, const LipLandmarkOptions& options) {
  const Eigen::Matrix3Xd mean = model.SynthesizePoints(
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.parameter_names().size())));
  LipLandmarks l;
  std::vector<int> corners;
  for (int i = 0; i < model.point_count(); ++i) {
    if (model.points()[static_cast<std::size_t>(i)].InGroup(groups::kLipCorners)) {
      corners.push_back(i);
    }
  }
  if (corners.size() != 2) {
    throw core::InputError("the shape model has " + std::to_string(corners.size()) +
                           " points in group 'lip_corners', expected 2 (the lip width A')");
  }
  const bool first_is_right = mean(0, corners[0]) < mean(0, corners[1]);  // x to the left
  l.corner_right = first_is_right ? corners[0] : corners[1];
  l.corner_left = first_is_right ? corners[1] : corners[0];

  auto only = [](std::string_view lip, std::string_view other) {
    return [lip, other](const ModelPoint& p) { return p.InGroup(lip) && !p.InGroup(other); };
  };
  auto inner = [&](std::string_view lip, std::string_view other) {
    return [&options, lip, other](const ModelPoint& p) {
      return p.InGroup(lip) && !p.InGroup(other) && p.name.rfind(options.inner_prefix, 0) == 0;
    };
  };
  auto abs_x = [](const Eigen::Vector3d& x) { return std::abs(x.x()); };
  auto minus_z = [](const Eigen::Vector3d& x) { return -x.z(); };
  const auto upper = groups::kUpperLip, lower = groups::kLowerLip;
  l.inner_upper = BestPoint(model, mean, inner(upper, lower), abs_x);
  l.inner_lower = BestPoint(model, mean, inner(lower, upper), abs_x);
  l.upper_front = BestPoint(model, mean, only(upper, lower), minus_z);
  l.lower_front = BestPoint(model, mean, only(lower, upper), minus_z);
  if (l.inner_upper < 0 || l.inner_lower < 0) {
    throw core::InputError("the shape model has no inner-contour point (name starting with '" +
                           options.inner_prefix +
                           "') on the upper and on the lower lip (the lip opening B')");
  }
  if (l.upper_front < 0 || l.lower_front < 0) {
    throw core::InputError(
        "the shape model has no point of group 'upper_lip' or 'lower_lip' (the protrusions)");
  }
  const int indices[6] = {l.corner_right, l.corner_left, l.inner_upper,
                          l.inner_lower,  l.upper_front, l.lower_front};
  for (int k = 0; k < 6; ++k)
    l.names[static_cast<std::size_t>(k)] = model.points()[indices[k]].name;
  return l;
}

double LipDescriptors::operator[](int k) const {
  switch (k) {
    case 0:
      return width;
    case 1:
      return opening;
    case 2:
      return lower_protrusion;
    default:
      return upper_protrusion;
  }
}

LipDescriptors MeasureLips(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                           const LipLandmarks& l) {
  LipDescriptors d;
  d.width = (points.col(l.corner_left) - points.col(l.corner_right)).norm();
  d.opening = points(1, l.inner_upper) - points(1, l.inner_lower);
  d.lower_protrusion = points(2, l.lower_front);
  d.upper_protrusion = points(2, l.upper_front);
  return d;
}

LipDescriptors MeasurePostureLips(const Eigen::VectorXd& posture, const LipLandmarks& landmarks) {
  const Eigen::Map<const Eigen::Matrix3Xd> points(posture.data(), 3, posture.size() / 3);
  return MeasureLips(points, landmarks);
}

}  // namespace plavis::tracker
