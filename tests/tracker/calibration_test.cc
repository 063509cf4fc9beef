#include "tracker/build/calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "tests/test_util.h"
#include "tests/tracker/lab.h"

namespace plavis::tracker {
namespace {

// The lab's cameras computed in double (mm and px values up to about 1000): double rounding.
constexpr double kDoubleRounding = 1e-9;
// 0.32835 px, the theory's RMS written by hand to five decimals.
constexpr double kHandValueRounding = 5e-5;
// The mean of rms² over 200 calibrations has a relative sd of √(2/69)/√200 = 1.2 %: about three.
constexpr double kRms2RatioTolerance = 0.04;

using lab::kDistance;
using lab::kFocal;
using lab::LabCamera;
using lab::Projected;

// The lab of the tests: four views of a head at the world origin (x to the face's left, y up,
// z out of the face, as the skull frame of the thesis, section 1.4.2), cameras 1 m away with a
// focal length of 1400 px and 720 × 576 images: two front views at ±15° and two profiles at
// ±90° about the vertical axis.

struct View {
  std::string name;
  double degrees;
};
const std::vector<View> kViews = {
    {"front_left", 15}, {"front_right", -15}, {"profile_left", 90}, {"profile_right", -90}};

/// `n` points spread over an ellipsoid of semi-axes (75, 100, 90) mm (a head), by the
/// Fibonacci lattice: heights evenly spaced along y, longitudes by the golden angle.
std::vector<Eigen::Vector3d> Ellipsoid(int n, double scale = 1) {
  std::vector<Eigen::Vector3d> out;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1 - (2.0 * i + 1) / n;
    const double r = std::sqrt(1 - y * y);
    const double phi = golden * i;
    out.push_back(scale * Eigen::Vector3d(75 * r * std::cos(phi), 100 * y, 90 * r * std::sin(phi)));
  }
  return out;
}

std::vector<Correspondence> Labels(const Matrix34& p, const std::vector<Eigen::Vector3d>& world,
                                   core::Rng* rng = nullptr, double sigma = 0) {
  std::vector<Correspondence> out;
  for (size_t i = 0; i < world.size(); ++i) {
    Eigen::Vector2d x = Projected(p, world[i]);
    if (rng) x += sigma * Eigen::Vector2d(core::Gaussian(*rng), core::Gaussian(*rng));
    out.push_back({"bead_" + std::to_string(i + 1), world[i], x});
  }
  return out;
}

/// Largest entry-wise difference of P and the truth, both scaled to P34 = 1, relative to the
/// largest entry of the truth.
double RelativeError(const Matrix34& p, const Matrix34& truth) {
  const Matrix34 a = p / p(2, 3), b = truth / truth(2, 3);
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

CalibrationOptions Options(DltMethod method, bool refine) {
  CalibrationOptions o;
  o.method = method;
  o.refine = refine;
  return o;
}

// The lab itself: each camera sees the origin at the principal point and is 1 m away
// (P34 = depth of the origin = 1000 before scaling), and the head fits in the images.
TEST(LabCamera, GeometryByHand) {
  for (const View& v : kViews) {
    const Matrix34 p = LabCamera(v.degrees);
    EXPECT_NEAR(p(2, 3), kDistance, kDoubleRounding) << v.name;
    const Eigen::Vector2d centre = Projected(p, Eigen::Vector3d::Zero());
    EXPECT_NEAR(centre.x(), 360, kDoubleRounding);
    EXPECT_NEAR(centre.y(), 288, kDoubleRounding);
    for (const Eigen::Vector3d& x : Ellipsoid(40)) {
      const Eigen::Vector2d u = Projected(p, x);
      EXPECT_TRUE(u.x() > 0 && u.x() < 720 && u.y() > 0 && u.y() < 576) << v.name;
    }
  }
  // The left profile (camera on +x) sees the face's front (+z) on the image's left... and a
  // point 100 mm up projects 100 · 1400 / 1000 = 140 px above the principal point.
  const Eigen::Vector2d up = Projected(LabCamera(90), Eigen::Vector3d(0, 100, 0));
  EXPECT_NEAR(up.x(), 360, kDoubleRounding);
  EXPECT_NEAR(up.y(), 288 - 140, kDoubleRounding);
  EXPECT_LT(Projected(LabCamera(90), Eigen::Vector3d(0, 0, 50)).x(), 360);
}

// (a) Exact labels: every method recovers P up to scale.
TEST(Calibrate, ExactLabelsEveryMethod) {
  const std::vector<Eigen::Vector3d> object = Ellipsoid(40);
  for (const View& v : kViews) {
    const Matrix34 truth = LabCamera(v.degrees);
    const std::vector<Correspondence> labels = Labels(truth, object);
    for (DltMethod method : {DltMethod::kThesis, DltMethod::kNormalised}) {
      for (bool refine : {false, true}) {
        SCOPED_TRACE(v.name + (method == DltMethod::kThesis ? " thesis" : " normalised") +
                     (refine ? " refined" : ""));
        const CalibrationResult r = Calibrate(v.name, labels, Options(method, refine));
        EXPECT_DOUBLE_EQ(r.P(2, 3), 1);
        EXPECT_LT(RelativeError(r.P, truth), 1e-9);
        EXPECT_LT(r.rms_px, 1e-6);
        ASSERT_EQ(r.residual_px.size(), labels.size());
        for (double e : r.residual_px) EXPECT_LT(e, 1e-6);
        if (!refine) {
          EXPECT_EQ(r.iterations, 0);
        }
      }
    }
  }
}

// (b) Gaussian noise σ = 0.25 px on n = 40 labels. At the least-squares optimum the residual
// sum of squares has expectation σ² (2n − 11) (2n measurements, 11 parameters), so the RMS of
// the 2D distances is σ √2 √((2n − 11) / (2n)) = 0.25 · √2 · √(69 / 80) = 0.32835 px, i.e.
// E[rms²] = σ² (2n − 11) / n = 0.0625 · 69 / 40 = 0.10781 px².
TEST(Calibrate, NoisyLabelsRmsMatchesTheory) {
  const double sigma = 0.25;
  const int n = 40;
  const double expected_rms2 = sigma * sigma * (2.0 * n - 11) / n;
  EXPECT_NEAR(std::sqrt(expected_rms2), 0.32835, kHandValueRounding);
  const std::vector<Eigen::Vector3d> object = Ellipsoid(n);
  core::Rng rng(core::kDefaultSeed);
  double sum_rms2 = 0;
  int count = 0;
  for (int trial = 0; trial < 50; ++trial) {
    for (const View& v : kViews) {
      const CalibrationResult r =
          Calibrate(v.name, Labels(LabCamera(v.degrees), object, &rng, sigma));
      // One calibration: Σ r²/σ² ~ χ²(69), outside [25, 150] with a probability of 2.3e-7
      // (below) and 6.2e-8 (above): rms = σ √(χ² / n) within [0.198, 0.484] px.
      EXPECT_GT(r.rms_px, 0.198);
      EXPECT_LT(r.rms_px, 0.484);
      EXPECT_GT(r.iterations, 0);
      sum_rms2 += r.rms_px * r.rms_px;
      ++count;
    }
  }
  // 200 calibrations: the mean of rms² has a relative sd of √(2/69)/√200 = 1.2 %.
  const double ratio = sum_rms2 / count / expected_rms2;
  RecordProperty("mean_rms2_over_theory", std::to_string(ratio));
  RecordProperty("rms_px", std::to_string(std::sqrt(sum_rms2 / count)));
  EXPECT_NEAR(ratio, 1, kRms2RatioTolerance);
}

// (b) Held-out points (25 points on the ellipsoid shrunk to 0.7, inside the calibration
// object): the normalised DLT refined on the reprojection error (the maximum-likelihood P)
// predicts their exact projections better than the thesis DLT on raw coordinates. The thesis
// DLT minimises an algebraic error, the reprojection error of each label weighted by its depth
// ratio P3·X / P34 = Z_i / Z_origin, which is 1 ± 0.1 for a head 1 m away: it is nearly
// optimal in this lab, and the gain of the refinement is small (about 0.25 % of the held-out
// RMS; over 10 seeds of 200 calibrations it was positive for 9, and the refined P was the
// better one for 58 % of the calibrations). Hence many calibrations, paired on the same labels.
// Order of the held-out error: 11 parameters from 2n = 80 measurements leave, at the
// calibration points, an average prediction error of σ √(2 · 11 / 80) = 0.131 px (2D RMS),
// less inside the object.
TEST(Calibrate, RefinedPredictsHeldOutPointsBetterThanThesisDlt) {
  const double sigma = 0.25;
  const std::vector<Eigen::Vector3d> object = Ellipsoid(40);
  const std::vector<Eigen::Vector3d> held_out = Ellipsoid(25, 0.7);
  core::Rng rng(core::kDefaultSeed + 1);
  double thesis = 0, refined = 0;
  int better = 0, count = 0;
  for (int trial = 0; trial < 150; ++trial) {
    for (const View& v : kViews) {
      const Matrix34 truth = LabCamera(v.degrees);
      const std::vector<Correspondence> labels = Labels(truth, object, &rng, sigma);
      const Matrix34 a = Calibrate(v.name, labels, Options(DltMethod::kThesis, false)).P;
      const Matrix34 b = Calibrate(v.name, labels, Options(DltMethod::kNormalised, true)).P;
      double ea = 0, eb = 0;
      for (const Eigen::Vector3d& x : held_out) {
        ea += (Projected(a, x) - Projected(truth, x)).squaredNorm();
        eb += (Projected(b, x) - Projected(truth, x)).squaredNorm();
      }
      thesis += ea;
      refined += eb;
      better += eb < ea;
      ++count;
    }
  }
  const double rms_thesis = std::sqrt(thesis / (count * held_out.size()));
  const double rms_refined = std::sqrt(refined / (count * held_out.size()));
  RecordProperty("held_out_rms_thesis_px", std::to_string(rms_thesis));
  RecordProperty("held_out_rms_refined_px", std::to_string(rms_refined));
  RecordProperty("refined_better", std::to_string(better) + "/" + std::to_string(count));
  EXPECT_LT(rms_refined, rms_thesis);
  EXPECT_GT(better, count / 2);
  EXPECT_LT(rms_refined, 0.131);
  EXPECT_GT(rms_refined, 0.05);
}

// (e) Errors and their messages.
TEST(Calibrate, TooFewCorrespondences) {
  const auto labels = Labels(LabCamera(15), Ellipsoid(4));
  EXPECT_EQ(MessageOf([&] { Calibrate("front_left", labels); }),
            "camera 'front_left': 4 correspondences, need at least 6");
}

TEST(Calibrate, NonFiniteWorldNamesThePoint) {
  auto labels = Labels(LabCamera(15), Ellipsoid(10));
  labels[3].world = Eigen::Vector3d(10, std::numeric_limits<double>::quiet_NaN(), 20.5);
  labels[3].image = Eigen::Vector2d(100, 200.25);
  EXPECT_EQ(MessageOf([&] { Calibrate("front_left", labels); }),
            "camera 'front_left': point 'bead_4': expected finite coordinates, got world "
            "(10, nan, 20.5) mm, image (100, 200.25) px");
}

TEST(Calibrate, NonFiniteImageNamesThePoint) {
  std::vector<Correspondence> labels;
  for (int i = 0; i < 8; ++i)
    labels.push_back(
        {"b" + std::to_string(i), Eigen::Vector3d(i, i * i, 1 + i % 3), Eigen::Vector2d(10, 20)});
  labels[5].world = Eigen::Vector3d(1, 2, 3);
  labels[5].image.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(MessageOf([&] { Calibrate("cam", labels); }),
            "camera 'cam': point 'b5': expected finite coordinates, got world (1, 2, 3) mm, "
            "image (inf, 20) px");
}

TEST(Calibrate, CoplanarObject) {
  // 12 beads on the plane z = 10 + 0.2 x (a flat calibration board), 60 × 60 mm.
  std::vector<Eigen::Vector3d> board;
  for (int i = 0; i < 12; ++i) {
    const double x = 20.0 * (i % 4), y = 30.0 * (i / 4);
    board.emplace_back(x, y, 10 + 0.2 * x);
  }
  const std::string expected =
      "camera 'profile_right': the 3D points are coplanar: the DLT needs a non-planar "
      "calibration object";
  auto message = [&] {
    return MessageOf([&] { Calibrate("profile_right", Labels(LabCamera(-90), board)); });
  };
  EXPECT_EQ(message().substr(0, expected.size()), expected) << message();
  // One bead 0.01 mm off the plane: a thickness ratio of order 1e-4, below the default 1e-3.
  board[5].z() += 0.01;
  EXPECT_EQ(message().substr(0, expected.size()), expected) << message();
  // With a threshold of 0 it is accepted (the exact labels still determine P).
  CalibrationOptions permissive;
  permissive.coplanarity_threshold = 0;
  EXPECT_NO_THROW(Calibrate("profile_right", Labels(LabCamera(-90), board), permissive));
}

// The thesis's P34 = 1 needs a world origin off the camera's focal plane: with the origin at
// the camera centre itself, P34 = P3 · (0, 0, 0, 1) = 0 and the normalised DLT says so.
TEST(Calibrate, OriginOnTheFocalPlane) {
  const Eigen::Vector3d centre(0, 0, kDistance);  // the camera of LabCamera(0)
  std::vector<Eigen::Vector3d> shifted;
  for (const Eigen::Vector3d& x : Ellipsoid(40)) shifted.push_back(x - centre);
  std::vector<Correspondence> labels = Labels(LabCamera(0), Ellipsoid(40));
  for (size_t i = 0; i < labels.size(); ++i) labels[i].world = shifted[i];
  EXPECT_EQ(MessageOf([&] { Calibrate("front", labels); }),
            "camera 'front': P34 is zero (the world origin lies on the camera's focal plane): "
            "expected an origin in front of the camera to scale P34 = 1");
}

TEST(CalibrationOptions, Check) {
  EXPECT_NO_THROW(CalibrationOptions{}.Check());
  CalibrationOptions o;
  o.max_iterations = 0;
  EXPECT_EQ(testing::InputErrorOf([&] { o.Check(); }),
            "max_iterations: expected at least 1, got 0");
  o = {};
  o.coplanarity_threshold = 1;
  EXPECT_EQ(testing::InputErrorOf([&] { o.Check(); }),
            "coplanarity_threshold: expected a ratio of singular values in [0, 1), got 1");
  o.coplanarity_threshold = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(o.Check(), core::InputError);
  o = {};
  o.method = static_cast<DltMethod>(7);
  EXPECT_EQ(testing::InputErrorOf([&] { o.Check(); }),
            "method: expected kThesis or kNormalised, got 7");
  // Calibrate refuses bad options, naming the camera.
  o = {};
  o.max_iterations = -3;
  EXPECT_EQ(MessageOf([&] { Calibrate("front_right", Labels(LabCamera(-15), Ellipsoid(10)), o); }),
            "camera 'front_right': max_iterations: expected at least 1, got -3");
}

}  // namespace
}  // namespace plavis::tracker
