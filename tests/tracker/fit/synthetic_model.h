#pragma once
// A small synthetic shape model for the tests of tracker/fit: 80 points on a face-like patch
// of a cylinder, and 7 smooth modes of 1-3 mm per σ that are not rigid motions.

#include <cmath>
#include <string>
#include <vector>

#include "core/random.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker::testing_fit {

inline ShapeModel SyntheticModel(int points = 80, std::uint64_t seed = 7) {
  core::Rng rng(seed);
  std::vector<ModelPoint> pts;
  Eigen::VectorXd mean(3 * points);
  for (int i = 0; i < points; ++i) {
    pts.push_back({"p" + std::to_string(i), {"bead"}});
    const double theta = -1.0 + 2.0 * core::UniformUnit(rng);  // ±57° around the face
    const double y = -60 + 120 * core::UniformUnit(rng);
    mean.segment<3>(3 * i) << 80 * std::sin(theta), y, 80 * std::cos(theta) - 70;
  }
  const int p = static_cast<int>(kParameterNames.size());
  Eigen::MatrixXd modes(3 * points, p);
  for (int k = 0; k < p; ++k) {
    const double amplitude = 1 + 2 * core::UniformUnit(rng);
    Eigen::Vector3d f, phase;
    for (int a = 0; a < 3; ++a) {
      f(a) = 0.02 + 0.06 * core::UniformUnit(rng);
      phase(a) = 6.28 * core::UniformUnit(rng);
    }
    for (int i = 0; i < points; ++i) {
      const Eigen::Vector3d x = mean.segment<3>(3 * i);
      for (int a = 0; a < 3; ++a) {
        modes(3 * i + a, k) = amplitude * std::sin(f(a) * x((a + 1) % 3) +
                                                   f((a + 1) % 3) * x((a + 2) % 3) + phase(a));
      }
    }
  }
  return ShapeModel(pts, mean, modes, kParameterNames);
}

}  // namespace plavis::tracker::testing_fit
