// The search strategy around the tracker's optimiser (tracker/track/search_stages.h): the rigid
// pre-fit on a synthetic frame drawn at a known pose, the restarts, and the options' checks.
#include "tracker/track/search_stages.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/test_util.h"
#include "tracker/appearance/appearance_model.h"
#include "tracker/appearance/gaussian_filters.h"

namespace plavis::tracker {
namespace {

// 0.5 px of reprojection is 2 mm of depth (offsets ≤ 150 px scale by dz / 600).
constexpr double kDepthTolerance_mm = 2.0;
// 0.5 px at the least sensitive axis: 0.15 mm / 16 mm of relief.
constexpr double kRotationTolerance_rad = 0.0094;

constexpr double kFocalPx = 2000, kDepthMm = 600;  // 3.33 px per mm at the face
constexpr int kImageSize = 400;
constexpr double kBlobSigmaPx = 6;

/// A camera at the world origin looking along +z, principal point at the image's centre.
Matrix34 Camera() {
  Matrix34 P;
  P << kFocalPx, 0, kImageSize / 2.0, 0, 0, kFocalPx, kImageSize / 2.0, 0, 0, 0, 1, 0;
  return P;
}

/// 16 points on a 4 × 4 grid 30 mm apart in the skull frame, on a bowl of depth
/// z = 0.008 (x² + y²) − 16 mm (the centre 16 mm nearer the camera than the plane of the
/// corners, as a nose is), so that every rotation moves some projections; one (unused) mode.
ShapeModel Grid() {
  std::vector<ModelPoint> points;
  Eigen::VectorXd mean(3 * 16);
  for (int i = 0; i < 16; ++i) {
    const double x = -45 + 30 * (i % 4), y = -45 + 30 * (i / 4);
    points.push_back({"p" + std::to_string(i), {"bead"}});
    mean.segment<3>(3 * i) << x, y, 0.008 * (x * x + y * y) - 16;
  }
  return ShapeModel(points, mean, Eigen::MatrixXd::Zero(3 * 16, 1), {"jaw1"});
}

std::vector<float> Project(const ShapeModel& shape, const RigidMotion& pose) {
  const Eigen::Matrix3Xd x = shape.SynthesizePoints(Eigen::VectorXd::Zero(1));
  std::vector<float> uv(2 * x.cols());
  ProjectPoints(Camera(), pose, x, uv.data());
  return uv;
}

/// The frame: grey 200 with a blue blob at each point's projection under the drawn pose (a
/// Gaussian of σ 6 px: blue +50, green and red −150 grey levels at its centre, like the
/// virtual speaker's beads). The blobs are 100 px apart, so that each is isolated.
cv::Mat DrawFrame(const std::vector<float>& uv) {
  cv::Mat bgr(kImageSize, kImageSize, CV_8UC3);
  for (int y = 0; y < kImageSize; ++y) {
    for (int x = 0; x < kImageSize; ++x) {
      double g = 0;
      for (std::size_t i = 0; i < uv.size(); i += 2) {
        const double du = x - uv[i], dv = y - uv[i + 1];
        g += std::exp(-(du * du + dv * dv) / (2 * kBlobSigmaPx * kBlobSigmaPx));
      }
      const auto blue = static_cast<unsigned char>(std::lround(200 + 50 * g));
      const auto other = static_cast<unsigned char>(std::lround(200 - 150 * g));
      bgr.at<cv::Vec3b>(y, x) = {blue, other, other};
    }
  }
  return bgr;
}

/// The local appearance model of the blobs, built as tracker/appearance builds one from a
/// training image at a known pose: LA0 = the descriptors of `planes` at the points'
/// projections `uv`; no mode (la_cst). Blue on grey: Cb is large at a blob, 0 between them.
LocalAppearanceModel BlobModel(const DescriptorPlanes& planes, const std::vector<float>& uv,
                               const LocalFilterOptions& filter) {
  LocalAppearanceModel m;
  m.kind = AppearanceKind::kLaCst;
  m.parameters = {"jaw1"};
  for (int i = 0; i < 16; ++i) {
    m.points.push_back(i);
    m.point_names.push_back("p" + std::to_string(i));
  }
  m.filter = filter;
  m.la0.resize(8 * 16);
  SampleDescriptors(planes, uv.data(), 16, m.la0.data());
  m.mla = Eigen::MatrixXf::Zero(8 * 16, 0);
  return m;
}

double WorstReprojectionPx(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); i += 2)
    worst = std::max(worst, std::hypot(double(a[i] - b[i]), double(a[i + 1] - b[i + 1])));
  return worst;
}

TEST(RigidPrefit, RecoversTheHeadPoseOfAFrameDrawnAtAKnownPose) {
  const ShapeModel shape = Grid();
  RigidMotion truth;
  truth.t = {2.0, -1.5, kDepthMm};
  truth.r = {0.03, -0.02, 0.01};  // 1.7°, −1.1°, 0.6°
  const std::vector<float> drawn = Project(shape, truth);
  const cv::Mat frame = DrawFrame(drawn);
  // The start: 2-3 mm and 1-2° off, as a take's first frame is from the reference pose.
  RigidMotion start;
  start.t = {0, 0, kDepthMm + 3};
  ASSERT_GT(WorstReprojectionPx(Project(shape, start), drawn), 8.0) << "the start is far";

  LocalFilterOptions filter_options;
  filter_options.sigma_px = 3.5;
  LocalFilter filter(filter_options);
  DescriptorPlanes planes;
  filter.FilterFrame(frame, cv::Rect(0, 0, kImageSize, kImageSize), &planes);
  // The model from a training image at the reference pose (the start), the frame at the truth:
  // the same blobs, elsewhere.
  const std::vector<float> at_start = Project(shape, start);
  DescriptorPlanes training;
  filter.FilterFrame(DrawFrame(at_start), cv::Rect(0, 0, kImageSize, kImageSize), &training);
  const LocalAppearanceModel model = BlobModel(training, at_start, filter_options);
  const ParameterLayout layout{1, true};
  LocalAppearanceCost cost(shape, model, Camera(), layout);
  cost.SetFrame(&planes);
  SearchOptions search;  // the default steps of the pre-fit: 2 mm, 2°
  NelderMead solver(6, RigidPrefitOptions(NelderMeadOptions{}, search));
  const Eigen::VectorXd alpha = Eigen::VectorXd::Zero(1);
  const NelderMeadResult r = FitPoseAlone(solver, cost, layout, alpha, start);

  ASSERT_EQ(r.x.size(), 7);
  EXPECT_EQ(r.x[0], 0) << "α is held";
  EXPECT_LE(r.evaluations, 1000);
  const RigidMotion found = layout.Pose(r.x.data(), start);
  // Tolerances from the drawing's geometry: every point back within 0.5 px of its blob (a
  // twelfth of the blob's σ); across the line of sight 0.5 px is 0.5 × 600 / 2000 = 0.15 mm; a
  // depth change dz scales the offsets from the image centre (≤ 150 px) by dz / 600, so 0.5 px
  // is 2 mm of depth; a rotation of θ rad moves the bowl's points (16 mm of relief, 45 mm of
  // half-width) by at most 45 θ mm, i.e. 0.5 px for θ ≈ 0.15 / 16 ≈ 0.0094 rad at the least
  // sensitive axis (the out-of-plane ones, which move the 16 mm relief across the line of
  // sight).
  EXPECT_LT(WorstReprojectionPx(Project(shape, found), drawn), 0.5);
  EXPECT_NEAR(found.t.x(), truth.t.x(),
              0.15 + 16 * kRotationTolerance_rad);  // tx trades with ry over the relief
  EXPECT_NEAR(found.t.y(), truth.t.y(), 0.15 + 16 * kRotationTolerance_rad);
  EXPECT_NEAR(found.t.z(), truth.t.z(), kDepthTolerance_mm);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(found.r[a], truth.r[a], kRotationTolerance_rad) << "axis " << a;
  EXPECT_LT(r.f, cost(layout.Pack(alpha, start).data()) / 10) << "ε fell tenfold";
}

/// A cost with its minimum at (1, −2): a stretched quadratic valley.
double Valley(const double* x) {
  const double a = x[0] - 1, b = x[1] + 2;
  return 100 * (a - b) * (a - b) + (a + b) * (a + b);
}

TEST(RestartFromBest, NeverReturnsAWorsePointAndSumsTheEvaluations) {
  NelderMeadOptions o;
  o.delta_a = 1e-2;  // loose, so that the first run stops short of the minimum
  o.delta_r = 1e9;
  o.delta_d = 1e9;
  o.default_step = 1;
  NelderMead solver(2, o);
  NelderMeadResult total;
  Accumulate(&total, solver.Minimize(Valley, Eigen::Vector2d(4, 4)));
  const double once = total.f;
  const int first_evals = total.evaluations;
  RestartFromBest(solver, Valley, 10, 1e-2, &total);
  EXPECT_LE(total.f, once);
  EXPECT_GT(total.evaluations, first_evals) << "at least one restart ran";
  EXPECT_LE(total.evaluations, first_evals + 10 * 1000);
  // The minimum is ε = 0 at (1, −2); the restarts bring the point nearer than the first run.
  EXPECT_LT(std::hypot(total.x[0] - 1, total.x[1] + 2), 1.0);
  // No restart asked: nothing changes.
  NelderMeadResult none = total;
  RestartFromBest(solver, Valley, 0, 1e-2, &none);
  EXPECT_EQ(none.evaluations, total.evaluations);
  EXPECT_EQ(none.f, total.f);
}

TEST(Accumulate, KeepsTheBetterPointAndFlagsTheBudget) {
  NelderMeadResult total, a, b;
  a.x = Eigen::Vector2d(1, 1);
  a.f = 3;
  a.evaluations = 10;
  b.x = Eigen::Vector2d(2, 2);
  b.f = 5;
  b.evaluations = 7;
  b.stop = NelderMeadStop::kMaxEvaluations;
  Accumulate(&total, a);
  Accumulate(&total, b);
  EXPECT_EQ(total.f, 3);
  EXPECT_EQ(total.x[0], 1);
  EXPECT_EQ(total.evaluations, 17);
  EXPECT_EQ(total.stop, NelderMeadStop::kMaxEvaluations);
}

TEST(SearchOptions, DefaultsAreTheThesisSearchAndBadValuesAreNamed) {
  // The thesis's single search on every frame: no stage won the study of the search stages on
  // the sentences (docs/TRACKING.md).
  const SearchOptions d;
  EXPECT_NO_THROW(d.Check());
  EXPECT_EQ(d.prediction, Prediction::kPrevious);
  EXPECT_FALSE(d.rigid_prefit);
  EXPECT_TRUE(d.coarse_scales.empty());
  EXPECT_EQ(d.first_frame_restarts, 0);
  EXPECT_EQ(d.restarts, 0);
  SearchOptions o;
  const auto error = [&] { return testing::InputErrorOf([&] { o.Check(); }); };
  o.coarse_scales = {4, 1};
  EXPECT_NE(error().find("--coarse-scales"), std::string::npos) << error();
  o = {};
  o.rigid_prefit = true;
  o.rigid_step_mm = 0;
  EXPECT_NE(error().find("--rigid-step-mm"), std::string::npos);
  o = {};
  o.rigid_prefit = true;
  o.rigid_step_deg = NAN;
  EXPECT_NE(error().find("--rigid-step-deg"), std::string::npos);
  o = {};
  o.first_frame_restarts = -1;
  EXPECT_NE(error().find("--first-frame-restarts"), std::string::npos);
  o = {};
  o.restarts = 21;
  EXPECT_NE(error().find("--restarts"), std::string::npos);
}

TEST(SearchOptions, ParsesPredictionsAndScales) {
  EXPECT_EQ(ParsePrediction("velocity-checked", "--prediction"), Prediction::kVelocityChecked);
  EXPECT_STREQ(PredictionName(Prediction::kVelocityChecked), "velocity-checked");
  EXPECT_THROW(ParsePrediction("kalman", "--prediction"), core::InputError);
  EXPECT_EQ(ParseCoarseScales("4, 2", "--coarse-scales"), (std::vector<double>{4, 2}));
  EXPECT_TRUE(ParseCoarseScales("", "--coarse-scales").empty());
  EXPECT_TRUE(ParseCoarseScales("none", "--coarse-scales").empty());
  try {
    ParseCoarseScales("4,x", "--coarse-scales");
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--coarse-scales: 'x'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace plavis::tracker
