// Tests of the local appearance's filters (tracker/appearance/gaussian_filters.h): the
// truncation rule of footnote 27, the taps of eq. 2.3-2.5, their responses to polynomial
// images (closed forms), the colour matrix of eq. 2.6-2.7 and the bilinear descriptors.
// Hand values were computed with Python's math module (math.erfc, math.exp) as noted.

#include "tracker/appearance/gaussian_filters.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <functional>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

// The taps as computed by hand, to 12 decimals.
constexpr double kHandTapsRounding = 1e-12;
// Separable convolutions in double on exact polynomials, rounding growing with the values:
// responses of order 1 (and x up to about 40), 2x and y, and xy up to about 1000.
constexpr double kUnitRounding = 1e-9;
constexpr double kLinearRounding = 1e-8;
constexpr double kProductRounding = 1e-7;
// Sums of a few taps, and σ scaled by 2/3 of 3 px/mm's value: double rounding.
constexpr double kDoubleRounding = 1e-12;
// Eq. 2.7 prints the matrix of eq. 2.6 rounded to 4 decimals: half a unit of the last.
constexpr double kPrintedMatrixRounding = 5e-5;
// The descriptors are floats (relative precision 6e-8): values up to 128 within 1e-3, slopes of
// order 1 within 1e-4; the hand value of Cb*Gy, −0.1195219, is written to seven decimals.
constexpr double kFloatValueTolerance = 1e-3;
constexpr double kFloatSlopeTolerance = 1e-4;
constexpr double kHandSlopeRounding = 1e-5;

// 1 − sqrt(1 − 1e-5) = 5.0000125e-6.
TEST(GaussianFilters, HalfSizeFollowsTheThesisRule) {
  // σ = 3 (fig. 2.9): erfc(9/3) = 2.209e-5 > 5.0e-6, erfc(10/3) = 2.428e-6 ≤ 5.0e-6 → m − 1 = 10,
  // n = 21.
  EXPECT_EQ(FilterHalfSize(3, 1e-5), 11);
  EXPECT_EQ(MakeGaussianTaps(3).size(), 21);
  // σ = 1: erfc(3) = 2.209e-5 > 5e-6, erfc(4) = 1.54e-8 → m = 5, n = 9.
  EXPECT_EQ(FilterHalfSize(1, 1e-5), 5);
  // σ0 = 5.4174 (the thesis's teleconference scale): erfc(17/5.4174) = 9.09e-6 > 5e-6,
  // erfc(18/5.4174) = 2.62e-6 → m = 19, n = 37.
  EXPECT_EQ(FilterHalfSize(5.4174, 1e-5), 19);
  // σ = 0.3: erfc(1/0.3) = 2.4e-6 already holds for m = 2, but m must be greater than two.
  EXPECT_EQ(FilterHalfSize(0.3, 1e-5), 3);
  // The true Gaussian mass, erfc((m − 1) / (σ √2)): σ = 3 → m − 1 ≥ 13.7 → m = 15, n = 29.
  EXPECT_EQ(FilterHalfSize(3, 1e-5, TruncationRule::kGaussianMass), 15);
  // A larger error, fewer taps: e = 1e-2 → threshold 5.0126e-3; σ = 3: erfc(6/3) = 4.68e-3
  // ≤ 5.01e-3 and erfc(5/3) = 1.86e-2 > → m = 7.
  EXPECT_EQ(FilterHalfSize(3, 1e-2), 7);
  EXPECT_THROW(FilterHalfSize(0, 1e-5), core::InputError);
  EXPECT_THROW(FilterHalfSize(1, 1.5), core::InputError);
}

TEST(GaussianFilters, TapsOfSigmaOneByHand) {
  // exp(−i²/2) for i = 0 … 4: 1, 0.60653066, 0.13533528, 0.011108997, 0.00033546263; their sum
  // over −4 … 4 is 2.50662080423; Σ i² k0 = 0.99992799983, so A1 = 1.00007200536.
  const GaussianTaps t = MakeGaussianTaps(1.0);
  ASSERT_EQ(t.m, 5);
  const double k0[] = {0.000133830625, 0.004431861620, 0.053991127421, 0.241971445657,
                       0.398943469356};
  const double k1[] = {-0.000535361045, -0.013296542213, -0.107990030142, -0.241988868897, 0};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(t.k0[i], k0[i], kHandTapsRounding) << i;
    EXPECT_NEAR(t.k0[8 - i], k0[i], kHandTapsRounding) << i;
    EXPECT_NEAR(t.k1[i], k1[i], kHandTapsRounding) << i;
    EXPECT_NEAR(t.k1[8 - i], -k1[i], kHandTapsRounding) << i;
  }
}

/// Correlates a float image with 1D taps along x and y (what the descriptors apply).
cv::Mat Apply(const cv::Mat& image, const std::vector<double>& kx, const std::vector<double>& ky) {
  cv::Mat out;
  cv::sepFilter2D(image, out, CV_64F, cv::Mat(kx), cv::Mat(ky), cv::Point(-1, -1), 0,
                  cv::BORDER_REFLECT_101);
  return out;
}

cv::Mat Polynomial(int size, const std::function<double(double, double)>& f) {
  cv::Mat m(size, size, CV_64F);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) m.at<double>(y, x) = f(x, y);
  }
  return m;
}

TEST(GaussianFilters, RespondCorrectlyToPolynomials) {
  // Footnote 25: the normalisations make the filters exact on polynomials: k1 ⋆ x = 1,
  // k1 ⋆ x² = 2x, (k1 ⊗ k0) ⋆ xy = y, k0 ⋆ x = x, k0 ⋆ xy = xy (odd moments vanish), and at the
  // origin k2 ⋆ x² = 2 (Σ i²/2 k2 = 1 and Σ i k2 = 0). Checked away from the border.
  const GaussianTaps t = MakeGaussianTaps(2.5);
  const int m = t.m, size = 2 * m + 30;
  const std::vector<double> one = {1.0};
  const cv::Mat x = Polynomial(size, [](double x, double) { return x; });
  const cv::Mat y = Polynomial(size, [](double, double y) { return y; });
  const cv::Mat x2 = Polynomial(size, [](double x, double) { return x * x; });
  const cv::Mat xy = Polynomial(size, [](double x, double y) { return x * y; });
  const cv::Mat gx_x = Apply(x, t.k1, t.k0), gy_x = Apply(x, t.k0, t.k1);
  const cv::Mat gx_y = Apply(y, t.k1, t.k0), gy_y = Apply(y, t.k0, t.k1);
  const cv::Mat g0_x = Apply(x, t.k0, t.k0), gx_x2 = Apply(x2, t.k1, t.k0);
  const cv::Mat gx_xy = Apply(xy, t.k1, t.k0), gy_xy = Apply(xy, t.k0, t.k1);
  const cv::Mat g0_xy = Apply(xy, t.k0, t.k0);
  for (int r = m; r < size - m; r += 7) {
    for (int c = m; c < size - m; c += 5) {
      EXPECT_NEAR(gx_x.at<double>(r, c), 1, kUnitRounding);
      EXPECT_NEAR(gy_x.at<double>(r, c), 0, kUnitRounding);
      EXPECT_NEAR(gx_y.at<double>(r, c), 0, kUnitRounding);
      EXPECT_NEAR(gy_y.at<double>(r, c), 1, kUnitRounding);
      EXPECT_NEAR(g0_x.at<double>(r, c), c, kUnitRounding);
      EXPECT_NEAR(gx_x2.at<double>(r, c), 2.0 * c, kLinearRounding);
      EXPECT_NEAR(gx_xy.at<double>(r, c), r, kLinearRounding);
      EXPECT_NEAR(gy_xy.at<double>(r, c), c, kLinearRounding);
      EXPECT_NEAR(g0_xy.at<double>(r, c), double(r) * c, kProductRounding);
    }
  }
  double k2_on_x2 = 0;  // (k2 ⋆ x²)(0) = Σ i² k2(i)
  for (int j = 0; j < t.size(); ++j) k2_on_x2 += std::pow(j - (m - 1), 2) * t.k2[j];
  EXPECT_NEAR(k2_on_x2, 2, kDoubleRounding);
}

TEST(ColourWeights, MatrixIsEquation27) {
  // Eq. 2.7 prints the matrix of eq. 2.6 rounded to 4 decimals.
  const auto m = ColourWeights{}.Matrix();
  const double printed[3][3] = {
      {0.2220, 0.7067, 0.0713}, {-0.1195, -0.3805, 0.5000}, {0.5000, -0.4542, -0.0458}};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(m[r][c], printed[r][c], kPrintedMatrixRounding) << r << c;
  }
  EXPECT_NO_THROW(ColourWeights{}.Check());
  EXPECT_NE(testing::InputErrorOf([] { ColourWeights{0.3, 0.3, 0.3}.Check(); }), "");
}

/// A constant BGR image.
cv::Mat Constant(int r, int g, int b) { return cv::Mat(40, 50, CV_8UC3, cv::Scalar(b, g, r)); }

TEST(LocalFilter, PureColoursGiveTheirYCbCr) {
  // By hand from eq. 2.6: red 255 → Y = 0.2220·255 = 56.61, Cb = −0.2220/(2·0.9287)·255 =
  // −30.478088, Cr = 127.5; blue 255 → Cb = 127.5, Cr = −0.0713/(2·0.778)·255 = −11.684769;
  // green 255 → Cb = −97.021912, Cr = −115.815231. On a constant image G0 gives the value (Σ k0 =
  // 1) and every derivative 0; Y*G0 is not a component (eq. 2.8).
  LocalFilterOptions o;
  o.sigma_px = 2;
  const LocalFilter filter(o);
  struct Case {
    cv::Mat image;
    double cb, cr;
  };
  const Case cases[] = {{Constant(255, 0, 0), -30.478088, 127.5},
                        {Constant(0, 255, 0), -97.021912, -115.815231},
                        {Constant(0, 0, 255), 127.5, -11.684769},
                        {Constant(255, 255, 255), 0, 0}};
  DescriptorPlanes planes;
  for (const Case& c : cases) {
    filter.FilterFrame(c.image, cv::Rect(5, 5, 30, 20), &planes);
    const float uv[] = {12.f, 14.f};
    float d[8];
    EXPECT_EQ(SampleDescriptors(planes, uv, 1, d), 0);
    EXPECT_NEAR(d[2], c.cb, kFloatValueTolerance);  // Cb*G0
    EXPECT_NEAR(d[5], c.cr, kFloatValueTolerance);  // Cr*G0
    for (const int k : {0, 1, 3, 4, 6, 7}) EXPECT_NEAR(d[k], 0, kFloatValueTolerance) << k;
  }
}

TEST(LocalFilter, RampsGiveTheirSlopes) {
  // A grey ramp R = G = B = 2u + 10 has Y = 2u + 10 (aR + aG + aB = 1), Cb = Cr = 0: Y*Gx = 2,
  // Y*Gy = 0. A blue ramp B = u has Cb = u/2 → Cb*Gx = 0.5, Cb*G0 = u/2; a red ramp R = v has
  // Cr = v/2 → Cr*Gy = 0.5, Cr*G0 = v/2 (and Cb = −0.1195 v: Cb*Gy = −0.119522).
  LocalFilterOptions o;
  o.sigma_px = 3;
  const LocalFilter filter(o);
  cv::Mat grey(100, 110, CV_8UC3), blue(100, 110, CV_8UC3), red(100, 110, CV_8UC3);
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 110; ++u) {
      const auto g = static_cast<std::uint8_t>(2 * u + 10 > 255 ? 255 : 2 * u + 10);
      grey.at<cv::Vec3b>(v, u) = {g, g, g};
      blue.at<cv::Vec3b>(v, u) = {static_cast<std::uint8_t>(u), 0, 0};
      red.at<cv::Vec3b>(v, u) = {0, 0, static_cast<std::uint8_t>(v)};
    }
  }
  DescriptorPlanes planes;
  // The roi's descriptors use the true neighbours outside it (the roi is well inside).
  filter.FilterFrame(grey, cv::Rect(30, 30, 40, 40), &planes);
  const float uv[] = {40.f, 50.f, 55.5f, 41.25f};
  float d[16];
  SampleDescriptors(planes, uv, 2, d);
  for (int p = 0; p < 2; ++p) {
    EXPECT_NEAR(d[8 * p + 0], 2, kFloatSlopeTolerance);
    EXPECT_NEAR(d[8 * p + 1], 0, kFloatSlopeTolerance);
  }
  filter.FilterFrame(blue, cv::Rect(30, 30, 40, 40), &planes);
  SampleDescriptors(planes, uv, 2, d);
  EXPECT_NEAR(d[3], 0.5, kFloatSlopeTolerance);
  EXPECT_NEAR(d[2], 20, kFloatValueTolerance);         // Cb*G0 at u = 40
  EXPECT_NEAR(d[8 + 2], 27.75, kFloatValueTolerance);  // bilinear at u = 55.5
  filter.FilterFrame(red, cv::Rect(30, 30, 40, 40), &planes);
  SampleDescriptors(planes, uv, 2, d);
  EXPECT_NEAR(d[7], 0.5, kFloatSlopeTolerance);
  EXPECT_NEAR(d[5], 25, kFloatValueTolerance);          // Cr*G0 at v = 50
  EXPECT_NEAR(d[8 + 5], 20.625, kFloatValueTolerance);  // v = 41.25
  EXPECT_NEAR(d[4], -0.1195219, kHandSlopeRounding);    // Cb*Gy
}

TEST(LocalFilter, PointsOutsideTheRoiAreClampedAndCounted) {
  const LocalFilter filter(LocalFilterOptions{});
  DescriptorPlanes planes;
  filter.FilterFrame(Constant(10, 20, 30), cv::Rect(0, 0, 20, 20), &planes);
  const float uv[] = {5.f, 5.f, 25.f, 3.f, NAN, 2.f};
  float d[24];
  EXPECT_EQ(SampleDescriptors(planes, uv, 3, d), 2);
  EXPECT_NEAR(d[8 + 2], d[2], kFloatSlopeTolerance);  // the same constant colour
  EXPECT_THROW(filter.FilterFrame(Constant(1, 2, 3), cv::Rect(100, 100, 5, 5), &planes),
               core::InputError);
}

TEST(LocalFilter, SigmaScalesWithTheResolution) {
  // 5.4174 px at 3 px/mm (the teleconference framing); the beads view's 2 px/mm: 3.6116 px.
  EXPECT_DOUBLE_EQ(LocalAppearanceSigma(3.0), 5.4174);
  EXPECT_NEAR(LocalAppearanceSigma(2.0), 3.6116, kDoubleRounding);
  EXPECT_THROW(LocalAppearanceSigma(0), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
