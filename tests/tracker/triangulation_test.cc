#include "tracker/build/triangulation.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "tests/tracker/lab.h"

namespace plavis::tracker {
namespace {

using lab::kDistance;
using lab::kFocal;
using lab::LabCamera;
using lab::Projected;

/// A point uniformly drawn in the head's box (±75, ±100, ±90) mm.
Eigen::Vector3d InHead(core::Rng& rng) {
  return {75 * (2 * core::UniformUnit(rng) - 1), 100 * (2 * core::UniformUnit(rng) - 1),
          90 * (2 * core::UniformUnit(rng) - 1)};
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

struct Lab {
  // The P of each camera as the thesis keeps them, scaled to P34 = 1.
  std::vector<Matrix34> p;
  Lab() {
    for (double d : {15.0, -15.0, 90.0, -90.0}) {
      const Matrix34 m = LabCamera(d);
      p.push_back(m / m(2, 3));
    }
  }
  std::vector<Observation> See(const Eigen::Vector3d& x, const std::vector<int>& cameras,
                               core::Rng* rng = nullptr, double sigma = 0) const {
    std::vector<Observation> out;
    for (int c : cameras) {
      Eigen::Vector2d u = Projected(p[c], x);
      if (rng) u += sigma * Eigen::Vector2d(core::Gaussian(*rng), core::Gaussian(*rng));
      out.push_back({&p[c], u});
    }
    return out;
  }
};

// (c) Exact projections: eq. 1.7 recovers the point from 2, 3 or 4 views, with and without the
// refinement, whatever pair of views (the two fronts 30° apart, a front and a profile, the
// two profiles 180° apart).
TEST(Triangulate, ExactProjections) {
  const Lab lab;
  core::Rng rng(core::kDefaultSeed);
  const std::vector<std::vector<int>> subsets = {{0, 1},    {0, 2},    {2, 3},      {1, 3},
                                                 {0, 1, 2}, {1, 2, 3}, {0, 1, 2, 3}};
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d x = InHead(rng);
    for (const auto& cameras : subsets) {
      for (bool refine : {false, true}) {
        const TriangulationResult r = Triangulate("p", lab.See(x, cameras), refine);
        EXPECT_LT((r.point - x).norm(), 1e-9) << cameras.size() << " views";
        EXPECT_LT(r.rms_px, 1e-9);
      }
    }
  }
  // A hand-checked case: the origin projects on the principal point of every view.
  const std::vector<Observation> views = {{&lab.p[0], {360, 288}}, {&lab.p[2], {360, 288}}};
  EXPECT_LT(Triangulate("origin", views).point.norm(), 1e-9);
}

// (c) Noise σ = 0.25 px. One view places a point, across its line of sight, to within
// σ · Z / f = 0.25 · 1000 / 1400 = 0.18 mm per direction. With the four views: y is seen by
// all four (sd 0.18 / √4 = 0.089 mm); x by the two fronts (weight cos² 15° each: sd
// 0.18 / √(2 cos² 15°) = 0.132 mm); z by the two profiles and, with weight sin² 15°, the
// fronts (sd 0.18 / √(2 + 2 sin² 15°) = 0.123 mm). The 3D error then has an RMS of
// √(0.089² + 0.132² + 0.123²) = 0.201 mm, and a median about 0.89 times that (the ratio of a
// Maxwell distribution's median to its RMS) ≈ 0.18 mm.
// The RMS reprojection distance: Σ r² / σ² ~ χ²(2n − 3), so E[rms²] = σ² (2n − 3) / n,
// 0.0625 · 5 / 4 = 0.078 px² with four views.
TEST(Triangulate, NoisyProjections) {
  // Σ r² / σ² ~ χ²(5) per point, so the mean of rms² / (σ² 5 / 4) over n = 1000 points has a
  // standard deviation of √(2 / 5) / √1000 = 0.020: three of them.
  constexpr double kRms2RatioTolerance = 0.06;
  const Lab lab;
  const double sigma = 0.25;
  core::Rng rng(core::kDefaultSeed + 7);
  std::vector<double> four, two, linear;
  double rms2 = 0;
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x = InHead(rng);
    const std::vector<Observation> views = lab.See(x, {0, 1, 2, 3}, &rng, sigma);
    const TriangulationResult r = Triangulate("p", views);
    four.push_back((r.point - x).norm());
    rms2 += r.rms_px * r.rms_px;
    linear.push_back((Triangulate("p", views, false).point - x).norm());
    two.push_back((Triangulate("p", lab.See(x, {0, 1}, &rng, sigma)).point - x).norm());
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  RecordProperty("median_error_4_views_mm", std::to_string(median(four)));
  RecordProperty("median_error_2_front_views_mm", std::to_string(median(two)));
  EXPECT_LT(median(four), 0.2);
  EXPECT_GT(median(four), 0.15);  // the noise is there, and of the predicted size
  EXPECT_NEAR(rms2 / n / (sigma * sigma * 5 / 4), 1, kRms2RatioTolerance);
  // Without refinement, eq. 1.7 with P34 = 1 is close to the optimum here (depth ratios
  // near 1) but not better.
  EXPECT_LT(median(linear), 0.2);
  EXPECT_LE(median(four), median(linear) * 1.01);
  // The two front views alone, 30° apart, measure depth poorly: σ_z ≈ 0.18 / (√2 sin 15°)
  // ≈ 0.49 mm.
  EXPECT_GT(median(two), 2 * median(four));
}

// (e) Errors.
TEST(Triangulate, Errors) {
  const Lab lab;
  const Eigen::Vector3d x(10, 20, 30);
  EXPECT_EQ(MessageOf([&] { Triangulate("chin_03", lab.See(x, {2})); }),
            "point 'chin_03': seen in 1 view, needs at least 2");
  EXPECT_EQ(MessageOf([&] { Triangulate("chin_03", {}); }),
            "point 'chin_03': seen in 0 views, needs at least 2");
  auto views = lab.See(x, {0, 1, 3});
  views[1].image = {250.5, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_EQ(MessageOf([&] { Triangulate("chin_03", views); }),
            "point 'chin_03': view 2: expected a finite image position, got (250.5, nan) px");
  views = lab.See(x, {0, 1});
  views[0].image = {100, std::numeric_limits<double>::infinity()};
  EXPECT_EQ(MessageOf([&] { Triangulate("lip_7", views); }),
            "point 'lip_7': view 1: expected a finite image position, got (100, inf) px");
  views = lab.See(x, {0, 1});
  views[1].P = nullptr;
  EXPECT_EQ(MessageOf([&] { Triangulate("lip_7", views); }),
            "point 'lip_7': view 2 has no projection matrix");
  Matrix34 bad = lab.p[0];
  bad(1, 2) = std::numeric_limits<double>::infinity();
  views[1].P = &bad;
  EXPECT_EQ(MessageOf([&] { Triangulate("lip_7", views); }),
            "point 'lip_7': view 2: expected a finite projection matrix");
  // The same camera twice: one line of sight.
  views = lab.See(x, {0, 0});
  EXPECT_EQ(MessageOf([&] { Triangulate("lip_7", views); }),
            "point 'lip_7': the lines of sight of its views are parallel: expected views from "
            "different camera positions");
}

}  // namespace
}  // namespace plavis::tracker
