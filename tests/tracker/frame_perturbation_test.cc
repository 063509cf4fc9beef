// The frame perturbation of robustness studies (tracker/track/frame_perturbation.h), checked
// against what it must do by definition: the statistics of perturbed-minus-clean pixels of a
// constant image (mean 0, standard deviation σ, independent between neighbours), the gain and
// offset on known pixel values worked out by hand, clipping at 0 and 255, the same frames for
// the same seed and frame, and validation naming the option.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "tests/test_util.h"
#include "tracker/track/frame_perturbation.h"
#include "tracker/track/track_video.h"

namespace plavis::tracker {
namespace {

// About 4 standard errors of the mean (8 / √180000 = 0.019).
constexpr double kNoiseMean = 0.08;
// About 4.6 standard errors of the deviation (8 / √360000 = 0.013).
constexpr double kNoiseSd = 0.06;
// The share of clipped draws, over the frame's draws (sampling).
constexpr double kShareAtBound = 0.01;
// The mean departure from the bound (7.98), over the frame's draws (sampling).
constexpr double kDepartureFromBound = 0.15;

cv::Mat Constant(int value, int width = 300, int height = 200) {
  return cv::Mat(height, width, CV_8UC3, cv::Scalar::all(value));
}

cv::Mat Perturbed(const FramePerturbation& p, cv::Mat frame, int index = 0) {
  FramePerturber(p).Apply(index, frame);
  return frame;
}

TEST(FramePerturbation, NoiseOfAConstantImageHasMeanZeroAndTheRequestedSigma) {
  FramePerturbation p;
  p.noise_sigma = 8;
  const cv::Mat out = Perturbed(p, Constant(128));
  // 300 × 200 × 3 = 180 000 values; far from the clipping bounds (128 ± 8 σ would be needed).
  double sum = 0, sum2 = 0, cross = 0;
  const int n = out.rows * out.cols * 3;
  for (int y = 0; y < out.rows; ++y) {
    const auto* row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double d = row[x][c] - 128.0;
        sum += d;
        sum2 += d * d;
        if (x + 1 < out.cols) cross += d * (row[x + 1][c] - 128.0);
      }
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // Standard error of the mean 8 / √180000 = 0.019; of the deviation 8 / √360000 = 0.013.
  // Rounding to integers adds a variance of 1/12: √(64 + 1/12) = 8.005.
  EXPECT_NEAR(mean, 0.0, kNoiseMean);
  EXPECT_NEAR(sd, 8.005, kNoiseSd);
  // Neighbouring pixels independent: correlation within 4 standard errors (1/√n) of 0.
  const double correlation = cross / (n - out.rows * 3) / (sd * sd);
  EXPECT_NEAR(correlation, 0.0, 4 / std::sqrt(n));
}

TEST(FramePerturbation, GainAndOffsetOnKnownPixelsRoundAndClip) {
  cv::Mat frame(1, 4, CV_8UC3);
  frame.at<cv::Vec3b>(0, 0) = {10, 100, 200};
  frame.at<cv::Vec3b>(0, 1) = {0, 3, 255};
  frame.at<cv::Vec3b>(0, 2) = {50, 181, 183};
  frame.at<cv::Vec3b>(0, 3) = {1, 2, 4};
  FramePerturbation bright;
  bright.gain = 1.4;  // 14, 140, 280 → 255; 0, 4.2 → 4, 357 → 255; 70, 253.4 → 253, 256.2 → 255
  const cv::Mat b = Perturbed(bright, frame.clone());
  EXPECT_EQ(b.at<cv::Vec3b>(0, 0), cv::Vec3b(14, 140, 255));
  EXPECT_EQ(b.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 4, 255));
  EXPECT_EQ(b.at<cv::Vec3b>(0, 2), cv::Vec3b(70, 253, 255));
  FramePerturbation dark;
  dark.gain = 0.6;
  dark.offset = -20;  // 6 − 20 → 0, 60 − 20 = 40, 120 − 20 = 100; 0, 1.8 → 0, 153 − 20 = 133
  const cv::Mat d = Perturbed(dark, frame.clone());
  EXPECT_EQ(d.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 40, 100));
  EXPECT_EQ(d.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 133));
  // 30 − 20 = 10, 108.6 − 20 = 88.6 → 89, 109.8 − 20 = 89.8 → 90; 0.6, 1.2, 2.4 − 20 → 0
  EXPECT_EQ(d.at<cv::Vec3b>(0, 2), cv::Vec3b(10, 89, 90));
  EXPECT_EQ(d.at<cv::Vec3b>(0, 3), cv::Vec3b(0, 0, 0));
  FramePerturbation lift;
  lift.offset = 7.4;  // 17.4 → 17, 107.4 → 107, 207.4 → 207
  EXPECT_EQ(Perturbed(lift, frame.clone()).at<cv::Vec3b>(0, 0), cv::Vec3b(17, 107, 207));
}

TEST(FramePerturbation, NoiseClipsAtBlackAndWhite) {
  FramePerturbation p;
  p.noise_sigma = 20;
  for (const int value : {0, 255}) {
    const cv::Mat out = Perturbed(p, Constant(value));
    // Every value stays in [0, 255] by type; the share left at the bound is the share of draws
    // that round to the bound or beyond: P(n < 0.5) = Φ(0.5 / 20) = 0.510.
    const int at_bound = static_cast<int>(cv::countNonZero(out.reshape(1) == value));
    const double share = static_cast<double>(at_bound) / (out.total() * 3);
    EXPECT_NEAR(share, 0.510, kShareAtBound) << value;
    // The mean departure from the bound is E[max(n, 0)] = σ / √(2π) = 7.98 (the half of the
    // draws that point out of [0, 255] is clipped to no departure).
    const double mean = cv::mean(out.reshape(1))[0];
    EXPECT_NEAR(std::abs(mean - value), 20 / std::sqrt(2 * M_PI), kDepartureFromBound) << value;
  }
}

TEST(FramePerturbation, TheSameSeedAndFrameGiveTheSameNoise) {
  FramePerturbation p;
  p.noise_sigma = 4;
  p.seed = 77;
  const cv::Mat a = Perturbed(p, Constant(100), 3), b = Perturbed(p, Constant(100), 3);
  EXPECT_EQ(cv::countNonZero(a.reshape(1) != b.reshape(1)), 0);
  // Another frame, another seed: other noise (values differ almost everywhere: P(equal) for two
  // independent draws of σ 4 is about 1 / (2 √π 4) = 7 %).
  const cv::Mat other_frame = Perturbed(p, Constant(100), 4);
  p.seed = 78;
  const cv::Mat other_seed = Perturbed(p, Constant(100), 3);
  const double n = static_cast<double>(a.total() * 3);
  EXPECT_GT(cv::countNonZero(a.reshape(1) != other_frame.reshape(1)) / n, 0.85);
  EXPECT_GT(cv::countNonZero(a.reshape(1) != other_seed.reshape(1)) / n, 0.85);
  // One perturber reused frame after frame draws as fresh ones do.
  FramePerturber reused(p);
  cv::Mat f3 = Constant(100), f4 = Constant(100);
  reused.Apply(4, f4);
  reused.Apply(3, f3);
  EXPECT_EQ(cv::countNonZero(f3.reshape(1) != other_seed.reshape(1)), 0);
}

TEST(FramePerturbation, NoPerturbationLeavesTheFrameAsItIs) {
  cv::Mat frame = Constant(0, 8, 8);
  cv::randu(frame, 0, 256);
  const cv::Mat before = frame.clone();
  EXPECT_FALSE(FramePerturbation().Active());
  FramePerturber(FramePerturbation()).Apply(0, frame);
  EXPECT_EQ(cv::countNonZero(frame.reshape(1) != before.reshape(1)), 0);
}

TEST(FramePerturbation, BadSettingsNameTheOption) {
  FramePerturbation p;
  const auto error = [&] { return testing::InputErrorOf([&] { p.Check(); }); };
  p.noise_sigma = -1;
  EXPECT_NE(error().find("--noise-sigma"), std::string::npos) << error();
  EXPECT_THROW(FramePerturber{p}, core::InputError);
  p = {};
  p.gain = 0;
  EXPECT_NE(error().find("--gain"), std::string::npos) << error();
  p.gain = NAN;
  EXPECT_NE(error().find("--gain"), std::string::npos) << error();
  p = {};
  p.offset = 300;
  EXPECT_NE(error().find("--offset"), std::string::npos) << error();
  // TrackOptions checks its perturbation (plavis track refuses before reading anything).
  TrackOptions o;
  o.perturbation.noise_sigma = 200;
  const std::string track_error = testing::InputErrorOf([&] { o.Check(); });
  EXPECT_NE(track_error.find("--noise-sigma"), std::string::npos) << track_error;
  // Frames that are not 8-bit are refused.
  cv::Mat wide(4, 4, CV_16UC3, cv::Scalar::all(1000));
  p = {};
  p.gain = 2;
  EXPECT_THROW(FramePerturber(p).Apply(0, wide), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
