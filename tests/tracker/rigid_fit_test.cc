#include "tracker/build/rigid_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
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

// Exact motions and a determinant, in double: rounding only.
constexpr double kDoubleRounding = 1e-12;
// The Cramér-Rao bound as recorded in the comment below (three significant digits), to about
// 0.5 %: it checks that the Jacobian is the intended one.
constexpr double kBoundRecorded_mm = 5e-4;
constexpr double kBoundRecorded_rad = 1e-5;
// 500 postures: the mean squared errors have a relative sd of at most √(2/500) = 6 % (about
// three of them), the mean rms² one of √(2/30)/√500 = 1.2 % (about four).
constexpr double kMeanSquaredErrorRatio = 0.2;
constexpr double kRms2RatioTolerance = 0.05;

using lab::kDistance;
using lab::kFocal;
using lab::LabCamera;
using lab::Projected;

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

enum Cam { kFrontLeft, kFrontRight, kProfileLeft, kProfileRight };

/// The six rigid points of the thesis (figure 1.4: nasal bone, temples, upper face) in a skull
/// frame whose origin is at the upper incisors (x to the face's left, y up, z out of the
/// face), mm, and the views that see each of them.
struct RigidPoint {
  std::string name;
  Eigen::Vector3d in_skull;
  std::vector<Cam> seen_by;
};
const std::vector<RigidPoint> kRigid = {
    {"nasal_bone", {0, 55, 12}, {kFrontLeft, kFrontRight, kProfileLeft, kProfileRight}},
    {"glabella", {0, 85, 2}, {kFrontLeft, kFrontRight, kProfileLeft, kProfileRight}},
    {"temple_left", {65, 70, -60}, {kFrontLeft, kProfileLeft}},
    {"temple_right", {-65, 70, -60}, {kFrontRight, kProfileRight}},
    {"forehead_left", {30, 105, -8}, {kFrontLeft, kFrontRight, kProfileLeft}},
    {"forehead_right", {-30, 105, -8}, {kFrontLeft, kFrontRight, kProfileRight}},
};

struct Lab {
  std::vector<Matrix34> p;
  Lab() {
    for (double d : {15.0, -15.0, 90.0, -90.0}) {
      const Matrix34 m = LabCamera(d);
      p.push_back(m / m(2, 3));
    }
  }
  /// Labels of the rigid points of a posture whose head moved by `motion`.
  std::vector<RigidPointLabels> Labels(const RigidMotion& motion, core::Rng* rng = nullptr,
                                       double sigma = 0) const {
    std::vector<RigidPointLabels> out;
    for (const RigidPoint& rp : kRigid) {
      RigidPointLabels l{rp.name, rp.in_skull, {}};
      const Eigen::Vector3d world = motion.Apply(rp.in_skull);
      for (Cam c : rp.seen_by) {
        Eigen::Vector2d u = Projected(p[c], world);
        if (rng) u += sigma * Eigen::Vector2d(core::Gaussian(*rng), core::Gaussian(*rng));
        l.labels.emplace_back(&p[c], u);
      }
      out.push_back(l);
    }
    return out;
  }
};

RigidMotion KnownMotion() {
  RigidMotion m;
  m.t = {3, -2, 5};
  m.r = {0.05, -0.1, 0.02};
  return m;
}

// AlignPoints on a hand-made rotation: 90° about z maps x → y, y → −x; with a translation.
TEST(AlignPoints, HandMadeRotation) {
  Eigen::Matrix3Xd from(3, 4), to(3, 4);
  from << 0, 1, 0, 0,  //
      0, 0, 1, 0,      //
      0, 0, 0, 1;
  // R = [[0, −1, 0], [1, 0, 0], [0, 0, 1]], t = (10, 20, 30).
  to << 10, 10, 9, 10,  //
      20, 21, 20, 20,   //
      30, 30, 30, 31;
  const RigidMotion m = AlignPoints(from, to);
  EXPECT_NEAR(m.r.x(), 0, kDoubleRounding);
  EXPECT_NEAR(m.r.y(), 0, kDoubleRounding);
  EXPECT_NEAR(m.r.z(), M_PI / 2, kDoubleRounding);
  EXPECT_TRUE(m.t.isApprox(Eigen::Vector3d(10, 20, 30), 1e-12));
  // A mirror image has no proper rotation onto the original: the best one has det +1 and
  // leaves a residual, instead of the reflection diag(1, 1, −1).
  Eigen::Matrix3Xd mirrored = from;
  mirrored.row(2) *= -1;
  const Eigen::Matrix3d r = AlignPoints(from, mirrored).Rotation();
  EXPECT_NEAR(r.determinant(), 1, kDoubleRounding);
  // Noisy correspondences of a general motion: recovered to the noise level.
  core::Rng rng(core::kDefaultSeed);
  Eigen::Matrix3Xd a(3, 30), b(3, 30);
  const RigidMotion truth = KnownMotion();
  for (int i = 0; i < 30; ++i) {
    a.col(i) = Eigen::Vector3d(100 * core::UniformUnit(rng), 100 * core::UniformUnit(rng),
                               100 * core::UniformUnit(rng));
    b.col(i) = truth.Apply(a.col(i));
  }
  const RigidMotion exact = AlignPoints(a, b);
  EXPECT_LT((exact.t - truth.t).norm(), 1e-10);
  EXPECT_LT((exact.r - truth.r).norm(), 1e-12);
  EXPECT_EQ(MessageOf([&] { AlignPoints(a.leftCols(2), b.leftCols(2)); }),
            "AlignPoints: 2 and 2 points: expected the same number of points, at least 3");
  EXPECT_EQ(MessageOf([&] { AlignPoints(a, b.leftCols(5)); }),
            "AlignPoints: 30 and 5 points: expected the same number of points, at least 3");
}

// (d) Exact labels: the known motion, from the Kabsch start and from a given start.
TEST(FitRigidMotion, ExactLabels) {
  const Lab lab;
  const RigidMotion truth = KnownMotion();
  const auto labels = lab.Labels(truth);
  const RigidFitResult fit = FitRigidMotion("a_01", labels);
  EXPECT_LT((fit.world_from_skull.t - truth.t).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((fit.world_from_skull.r - truth.r).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(fit.rms_px, 1e-9);
  const RigidMotion identity;
  const RigidFitResult from_identity = FitRigidMotion("a_01", labels, &identity);
  EXPECT_LT((from_identity.world_from_skull.t - truth.t).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((from_identity.world_from_skull.r - truth.r).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(from_identity.iterations, 1);
}

/// The labels of the known motion as a function of its 6 parameters (t, r), by hand.
Eigen::VectorXd Predicted(const Lab& lab, const Eigen::Matrix<double, 6, 1>& q) {
  RigidMotion m;
  m.t = q.head<3>();
  m.r = q.tail<3>();
  std::vector<double> out;
  for (const RigidPointLabels& l : lab.Labels(m)) {
    for (const auto& [p, u] : l.labels) {
      out.push_back(u.x());
      out.push_back(u.y());
    }
  }
  return Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size()));
}

// (d) Noise σ = 0.25 px on the 18 labels. Order by hand: one label places a point to
// σ Z / f = 0.18 mm across its line of sight; 36 measurements for 6 parameters leave
// ≈ 0.18 / √6 ≈ 0.07 mm per direction for the centroid of the rigid points, and a rotation
// error ≈ 0.07 mm / 70 mm (the points' spread) ≈ 1e-3 rad, which the lever from that centroid
// to the skull origin (the incisors, ~80 mm below) adds to t: ≈ 0.1 mm.
// Precisely, the least-squares estimate has the covariance σ² (JᵀJ)⁻¹ (the Cramér-Rao bound
// for Gaussian labels), J the derivatives of the 36 projections in (t, r) at the true motion,
// computed here by central differences of the hand-made projections: 0.0997 mm and 1.34e-3
// rad RMS per component for this set of 6 points. The fit must reach that bound (it is the
// maximum-likelihood estimate), not an arbitrary tolerance: with only these 6 rigid points, t
// cannot be known to better than ~0.1 mm at σ = 0.25 px.
TEST(FitRigidMotion, NoisyLabelsReachTheCramerRaoBound) {
  const Lab lab;
  const RigidMotion truth = KnownMotion();
  Eigen::Matrix<double, 6, 1> q;
  q << truth.t, truth.r;
  const double sigma = 0.25;
  Eigen::MatrixXd j(36, 6);
  for (int k = 0; k < 6; ++k) {
    const double h = 1e-6;
    Eigen::Matrix<double, 6, 1> plus = q, minus = q;
    plus(k) += h;
    minus(k) -= h;
    j.col(k) = (Predicted(lab, plus) - Predicted(lab, minus)) / (2 * h);
  }
  const Eigen::Matrix<double, 6, 6> covariance = sigma * sigma * (j.transpose() * j).inverse();
  const double t_bound = std::sqrt(covariance.topLeftCorner<3, 3>().trace() / 3);
  const double r_bound = std::sqrt(covariance.bottomRightCorner<3, 3>().trace() / 3);
  EXPECT_NEAR(t_bound, 0.0997, kBoundRecorded_mm);
  EXPECT_NEAR(r_bound, 1.34e-3, kBoundRecorded_rad);

  core::Rng rng(core::kDefaultSeed + 3);
  double t2 = 0, r2 = 0, rms2 = 0;
  const int trials = 500;
  for (int i = 0; i < trials; ++i) {
    const RigidFitResult fit = FitRigidMotion("a_01", lab.Labels(truth, &rng, sigma));
    t2 += (fit.world_from_skull.t - truth.t).squaredNorm() / 3;
    r2 += (fit.world_from_skull.r - truth.r).squaredNorm() / 3;
    rms2 += fit.rms_px * fit.rms_px;
  }
  const double t_rms = std::sqrt(t2 / trials), r_rms = std::sqrt(r2 / trials);
  RecordProperty("rms_t_error_mm", std::to_string(t_rms));
  RecordProperty("rms_r_error_rad", std::to_string(r_rms));
  // 500 postures: the mean squared errors have a relative sd of at most √(2/500) = 6 %.
  EXPECT_NEAR(t2 / trials / (t_bound * t_bound), 1, kMeanSquaredErrorRatio);
  EXPECT_NEAR(r2 / trials / (r_bound * r_bound), 1, kMeanSquaredErrorRatio);
  EXPECT_LT(t_rms, 0.12);
  EXPECT_LT(r_rms, 1.6e-3);
  // E[rms²] = σ² (36 − 6) / 18; relative sd of the mean √(2/30)/√500 = 1.2 %.
  EXPECT_NEAR(rms2 / trials / (sigma * sigma * 30 / 18), 1, kRms2RatioTolerance);
}

// (e) Errors.
TEST(FitRigidMotion, Errors) {
  const Lab lab;
  auto labels = lab.Labels(KnownMotion());
  // 5 labels: the nasal bone in 4 views, the glabella in 1.
  std::vector<RigidPointLabels> few = {labels[0], labels[1]};
  few[1].labels.resize(1);
  EXPECT_EQ(MessageOf([&] { FitRigidMotion("a_01", few); }),
            "posture 'a_01': 5 labels of rigid points, need at least 6");
  // 9 labels, but only 2 points seen in 2 views or more.
  few = {labels[0], labels[1], labels[2]};
  few[2].labels.resize(1);
  EXPECT_EQ(MessageOf([&] { FitRigidMotion("a_01", few); }),
            "posture 'a_01': 2 rigid points seen in at least 2 views, need at least 3");
  few[2].labels.clear();
  few.push_back(labels[3]);
  few[3].labels.resize(1);
  EXPECT_EQ(MessageOf([&] { FitRigidMotion("a_01", few); }),
            "posture 'a_01': 2 rigid points seen in at least 2 views, need at least 3");
  // Three collinear points.
  auto line = labels;
  line.resize(3);
  line[0].in_skull = {0, 0, 0};
  line[1].in_skull = {0, 10, 0};
  line[2].in_skull = {0, 25, 0};
  EXPECT_EQ(MessageOf([&] { FitRigidMotion("a_01", line); }),
            "posture 'a_01': the rigid points seen in at least 2 views are collinear: expected "
            "at least 3 points off a line to determine the head rotation");
  // Non-finite inputs, naming the point.
  auto bad = labels;
  bad[4].labels[1].second.x() = std::numeric_limits<double>::quiet_NaN();
  bad[4].labels[1].second.y() = 17;
  EXPECT_EQ(MessageOf([&] { FitRigidMotion("u_12", bad); }),
            "posture 'u_12': rigid point 'forehead_left': label 2: expected a finite image "
            "position, got (nan, 17) px");
  bad = labels;
  bad[2].labels[0].first = nullptr;
  EXPECT_EQ(MessageOf([&] { FitRigidMotion("u_12", bad); }),
            "posture 'u_12': rigid point 'temple_left': label 1: expected a finite projection "
            "matrix");
  bad = labels;
  bad[1].in_skull.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(MessageOf([&] { FitRigidMotion("u_12", bad); }),
            "posture 'u_12': rigid point 'glabella': expected finite skull coordinates");
}

}  // namespace
}  // namespace plavis::tracker
