// Tests of the lip descriptors and the 3D posture error (tracker/eval/lip_descriptors.h,
// posture_error.h) on the hand-made model of eval_hand_model.h and hand-placed points.

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "tests/tracker/eval_hand_model.h"
#include "tracker/eval/lip_descriptors.h"
#include "tracker/eval/posture_error.h"

namespace plavis::tracker {
namespace {

// Closed forms of the hand model (values of order 1 mm) against the code in double: double
// rounding; a rotation angle goes through a rotation matrix (and a rigid motion's RMS through the
// rotation of every point), so a little more; a 1e-9 rad angle keeps its relative precision.
constexpr double kDoubleRounding_mm = 1e-14;
constexpr double kRotationRounding_deg = 1e-12;
constexpr double kRotationRounding_mm = 1e-12;
constexpr double kTinyAngleRounding_deg = 1e-15;

using eval_testing::HandModel;
using eval_testing::HandRms;

TEST(LipDescriptors, FindsTheLandmarksOnTheMeanShape) {
  const LipLandmarks l = FindLipLandmarks(HandModel());
  EXPECT_EQ(l.names[0], "lip_outer_00");  // right corner: x = −25
  EXPECT_EQ(l.names[1], "lip_outer_08");
  EXPECT_EQ(l.names[2], "lip_inner_03");  // |x| = 0, not lip_inner_02 at x = −8
  EXPECT_EQ(l.names[3], "lip_inner_09");
  EXPECT_EQ(l.names[4], "lip_mid_00");  // z = 14, the upper lip's largest
  EXPECT_EQ(l.names[5], "lip_mid_01");  // z = 12
}

TEST(LipDescriptors, MeasuresTheMeanAndAPostureByHand) {
  const ShapeModel model = HandModel();
  const LipLandmarks l = FindLipLandmarks(model);
  const LipDescriptors rest = MeasurePostureLips(model.Synthesize(Eigen::Vector2d(0, 0)), l);
  EXPECT_DOUBLE_EQ(rest.width, 50);
  EXPECT_DOUBLE_EQ(rest.opening, 7);  // 3 − (−4)
  EXPECT_DOUBLE_EQ(rest.lower_protrusion, 12);
  EXPECT_DOUBLE_EQ(rest.upper_protrusion, 14);
  // α = (1.5, 0.5): A' = 50 + 1 = 51, B' = 7 + 3 = 10, Pi = 12 + 1.5 + 1 = 14.5, Ps = 15.
  const LipDescriptors d = MeasurePostureLips(model.Synthesize(Eigen::Vector2d(1.5, 0.5)), l);
  EXPECT_DOUBLE_EQ(d.width, 51);
  EXPECT_DOUBLE_EQ(d.opening, 10);
  EXPECT_DOUBLE_EQ(d.lower_protrusion, 14.5);
  EXPECT_DOUBLE_EQ(d.upper_protrusion, 15);
  EXPECT_DOUBLE_EQ(d[0], 51);
  EXPECT_DOUBLE_EQ(d[3], 15);
}

TEST(LipDescriptors, WidthIsTheThreeDimensionalCornerDistance) {
  const LipLandmarks l = FindLipLandmarks(HandModel());
  Eigen::Matrix3Xd p = HandModel().SynthesizePoints(Eigen::Vector2d(0, 0));
  p.col(0) << -15, 1, 2;  // corners 30 mm apart in x and 16 in z: 2 × (15, 8, 17) → 34 mm
  p.col(1) << 15, 1, 18;
  p(1, 4) = 3.5;  // lower inner lip above the upper one: a negative opening, kept signed
  const LipDescriptors d = MeasureLips(p, l);
  EXPECT_DOUBLE_EQ(d.width, 34);
  EXPECT_DOUBLE_EQ(d.opening, -0.5);
}

TEST(LipDescriptors, ModelsWithoutLipLandmarksAreInputErrors) {
  const ShapeModel hand = HandModel();
  std::vector<ModelPoint> points = hand.points();
  points[1].groups = {"lips", "upper_lip", "lower_lip"};  // one corner only
  const ShapeModel one_corner(points, hand.mean(), hand.modes(), hand.parameter_names());
  try {
    FindLipLandmarks(one_corner);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1 points in group 'lip_corners', expected 2"),
              std::string::npos);
  }
  LipLandmarkOptions other;
  other.inner_prefix = "inner_";
  EXPECT_THROW(FindLipLandmarks(hand, other), core::InputError);
}

TEST(PostureError, RmsHasTheClosedFormOfTheHandModel) {
  const ShapeModel model = HandModel();
  // Δα = (0.5, 0): (24 · 0.25 + 0.25) / 8 = 25/32 → 0.8838834764831844 mm.
  EXPECT_NEAR(PostureRms(model, Eigen::Vector2d(1.5, -1), Eigen::Vector2d(1, -1)),
              std::sqrt(25.0 / 32), kDoubleRounding_mm);
  // Δα = (0, 1): (6 + 4) / 8 = 1.25.
  EXPECT_NEAR(PostureRms(model, Eigen::Vector2d(0, 1), Eigen::Vector2d(0, 0)), std::sqrt(1.25),
              kDoubleRounding_mm);
  EXPECT_NEAR(PostureRms(model, Eigen::Vector2d(0.3, -0.7), Eigen::Vector2d(-1, 0.2)),
              HandRms(1.3, -0.9), kDoubleRounding_mm);
  EXPECT_THROW(PostureRms(model, Eigen::Vector3d(0, 0, 0), Eigen::Vector2d(0, 0)),
               core::InputError);
}

TEST(PostureError, PoseErrorsAreTheTranslationDistanceAndTheRotationAngle) {
  RigidMotion a, b;
  a.t = Eigen::Vector3d(3, 4, 0);
  a.r = Eigen::Vector3d(0, 0, 3 * M_PI / 180);
  const PoseError e = ComparePoses(a, b);
  EXPECT_NEAR(e.translation_mm, 5, kDoubleRounding_mm);
  EXPECT_NEAR(e.rotation_deg, 3, kRotationRounding_deg);
  b.r = Eigen::Vector3d(0.2, 0, 0);
  a.r = Eigen::Vector3d(0.2, 0, 1e-9);  // a tiny angle stays accurate
  EXPECT_NEAR(ComparePoses(a, b).rotation_deg, 1e-9 * 180 / M_PI, kTinyAngleRounding_deg);
  // A rigid translation of the head moves every point by it: world RMS = 5 mm.
  const ShapeModel model = HandModel();
  RigidMotion t;
  t.t = Eigen::Vector3d(0, 3, 4);
  EXPECT_NEAR(WorldRms(model, Eigen::Vector2d(0.1, 0.2), t, Eigen::Vector2d(0.1, 0.2), {}), 5,
              kRotationRounding_mm);
}

}  // namespace
}  // namespace plavis::tracker
