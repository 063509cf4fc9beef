// The temporal prior on the head pose (tracker/track/pose_prior.h): its factor 1 + μ q and its
// reference pose, against values worked by hand in the comments.
#include "tracker/track/pose_prior.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

// Hand values written with 7 decimals.
constexpr double kSevenDecimals = 1e-7;
// Hand values written with 8 decimals.
constexpr double kEightDecimals = 1e-8;

// The same formula evaluated in another order: only rounding differs.
constexpr double kRounding = 1e-12;

TEST(PosePriorFactor, IsOnePlusTheWeightTimesTheScaledSquaredDistance) {
  PosePriorOptions o;
  o.weight = 0.1;
  o.scale_mm = 2;
  o.scale_deg = 0.5;
  RigidMotion reference, pose;
  reference.t = {10, 20, 30};
  // t − t̄ = (3, 4, 0) mm over 2 mm: q = (9 + 16) / 4 = 6.25; 1 + 0.1 q = 1.625.
  pose.t = {13, 24, 30};
  EXPECT_NEAR(PosePriorFactor(pose, reference, o), 1.625, kRounding);
  // And rz − r̄z = 1° over 0.5°: q += 4, 1 + 0.1 · 10.25 = 2.025.
  pose.r = {0, 0, M_PI / 180};
  EXPECT_NEAR(PosePriorFactor(pose, reference, o), 2.025, kRounding);
  // At the reference: 1; with μ = 0: 1 wherever the pose is.
  EXPECT_EQ(PosePriorFactor(reference, reference, o), 1);
  o.weight = 0;
  EXPECT_EQ(PosePriorFactor(pose, reference, o), 1);
  EXPECT_FALSE(o.enabled());
}

TEST(PoseReference, AveragesThePastEstimatesWithTheTimeConstant) {
  PosePriorOptions o;
  o.time_constant_s = 1;
  PoseReference reference(o, 50);  // a = exp(−1 / 50) = 0.98019867
  EXPECT_TRUE(reference.empty());
  RigidMotion e;
  reference.Add(e);  // the first estimate itself
  EXPECT_FALSE(reference.empty());
  EXPECT_EQ(reference.pose().t.x(), 0);
  e.t = {10, 0, 0};
  e.r = {0.5, 0, 0};
  reference.Add(e);  // 0.98019867 · 0 + 0.01980133 · 10
  EXPECT_NEAR(reference.pose().t.x(), 0.1980133, kSevenDecimals);
  EXPECT_NEAR(reference.pose().r.x(), 0.00990066, kEightDecimals);
  reference.Add(e);  // 0.98019867 · 0.1980133 + 0.01980133 · 10 = 0.3921056
  EXPECT_NEAR(reference.pose().t.x(), 0.3921056, kSevenDecimals);

  o.time_constant_s = 0;  // the previous frame's pose
  PoseReference previous(o, 50);
  previous.Add(RigidMotion{});
  previous.Add(e);
  EXPECT_EQ(previous.pose().t.x(), 10);
  EXPECT_EQ(previous.pose().r.x(), 0.5);
}

TEST(PosePriorOptions, CheckNamesTheOptionAtFault) {
  EXPECT_NO_THROW(PosePriorOptions{}.Check());
  PosePriorOptions o;
  const auto error = [&] { return testing::InputErrorOf([&] { o.Check(); }); };
  o.weight = -1;
  EXPECT_EQ(error(), "--pose-prior: expected a finite μ ≥ 0, got -1");
  o = {};
  o.scale_mm = 0;
  EXPECT_EQ(error(), "--pose-prior-mm: expected a finite scale > 0 mm, got 0");
  o = {};
  o.scale_deg = NAN;
  EXPECT_EQ(error(), "--pose-prior-deg: expected a finite scale > 0°, got nan");
  o = {};
  o.time_constant_s = -0.5;
  EXPECT_EQ(error(), "--pose-prior-tau: expected a finite time constant ≥ 0 s, got -0.5");
}

}  // namespace
}  // namespace plavis::tracker
