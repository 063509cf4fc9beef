#include "tracker/appearance/gaussian_filters.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

namespace {

/// Grows the buffer to at least rows × cols (CV_32F) and returns a rows × cols view of it.
cv::Mat View(cv::Mat& buffer, int rows, int cols) {
  if (buffer.rows < rows || buffer.cols < cols || buffer.type() != CV_32F) {
    buffer.create(std::max(rows, buffer.rows), std::max(cols, buffer.cols), CV_32F);
  }
  return buffer(cv::Rect(0, 0, cols, rows));
}

cv::Mat Column(const std::vector<double>& taps) {
  cv::Mat k(static_cast<int>(taps.size()), 1, CV_32F);
  for (std::size_t i = 0; i < taps.size(); ++i) k.at<float>(static_cast<int>(i)) = taps[i];
  return k;
}

}  // namespace

int FilterHalfSize(double sigma, double e, TruncationRule rule) {
  if (!(sigma > 0) || !std::isfinite(sigma)) {
    throw core::InputError(core::Format("Gaussian filter: sigma = %g px, expected > 0", sigma));
  }
  if (!(e > 0 && e < 1)) {
    throw core::InputError(
        core::Format("Gaussian filter: truncation error e = %g, expected in (0, 1)", e));
  }
  // 1 − sqrt(1 − e) without cancellation for small e.
  const double threshold = e / (1 + std::sqrt(1 - e));
  const double scale = rule == TruncationRule::kThesis ? sigma : sigma * std::sqrt(2.0);
  constexpr int kMaxHalfSize = 1 << 16;
  for (int m = 3; m <= kMaxHalfSize; ++m) {  // "the smallest integer greater than two"
    if (std::erfc((m - 1) / scale) <= threshold) return m;
  }
  throw core::InputError(core::Format(
      "Gaussian filter: sigma = %g px needs more than %d taps per side", sigma, kMaxHalfSize));
}

GaussianTaps MakeGaussianTaps(double sigma, double e, TruncationRule rule) {
  GaussianTaps t;
  t.sigma = sigma;
  t.m = FilterHalfSize(sigma, e, rule);
  const int n = t.size();
  t.k0.resize(n), t.k1.resize(n), t.k2.resize(n);
  // Eq. 2.3: Σ k0 = 1.
  double sum0 = 0;
  for (int j = 0; j < n; ++j) {
    const double i = j - (t.m - 1);
    t.k0[j] = std::exp(-i * i / (2 * sigma * sigma));
    sum0 += t.k0[j];
  }
  for (double& k : t.k0) k /= sum0;
  // Eq. 2.4-2.5 with A1, A2 from Σ i k1(i) = 1 and Σ (i²/2) k2(i) = 1 (footnote 25).
  double moment1 = 0, moment2 = 0;
  for (int j = 0; j < n; ++j) {
    const double i = j - (t.m - 1);
    t.k1[j] = i / (sigma * sigma) * t.k0[j];
    t.k2[j] = (i * i - sigma * sigma) / (sigma * sigma * sigma * sigma) * t.k0[j];
    moment1 += i * t.k1[j];
    moment2 += i * i / 2 * t.k2[j];
  }
  for (double& k : t.k1) k /= moment1;
  for (double& k : t.k2) k /= moment2;
  return t;
}

std::array<std::array<double, 3>, 3> ColourWeights::Matrix() const {
  // Eq. 2.6.
  return {{{a_r, a_g, a_b},
           {-a_r / (2 * (1 - a_b)), -a_g / (2 * (1 - a_b)), 0.5},
           {0.5, -a_g / (2 * (1 - a_r)), -a_b / (2 * (1 - a_r))}}};
}

void ColourWeights::Check() const {
  for (const double a : {a_r, a_g, a_b}) {
    if (!(a > 0 && a < 1)) {
      throw core::InputError(core::Format(
          "colour weights: aR = %g, aG = %g, aB = %g, expected each in (0, 1)", a_r, a_g, a_b));
    }
  }
  if (std::abs(a_r + a_g + a_b - 1) > 1e-6) {
    throw core::InputError(
        core::Format("colour weights: aR + aG + aB = %.9g, expected 1", a_r + a_g + a_b));
  }
}

void LocalFilterOptions::Check() const {
  if (!(sigma_px > 0) || !std::isfinite(sigma_px)) {
    throw core::InputError(core::Format("local appearance: sigma_px = %g, expected > 0", sigma_px));
  }
  if (!(truncation_error > 0 && truncation_error < 1)) {
    throw core::InputError(core::Format(
        "local appearance: truncation_error = %g, expected in (0, 1)", truncation_error));
  }
  colour.Check();
}

double LocalAppearanceSigma(double px_per_mm, double reference_px_per_mm) {
  if (!(px_per_mm > 0) || !(reference_px_per_mm > 0) || !std::isfinite(px_per_mm) ||
      !std::isfinite(reference_px_per_mm)) {
    throw core::InputError(core::Format(
        "local appearance: scale %g px/mm (reference %g px/mm), expected finite and > 0", px_per_mm,
        reference_px_per_mm));
  }
  return kThesisSigmaPx * px_per_mm / reference_px_per_mm;
}

LocalFilter::LocalFilter(const LocalFilterOptions& options) : options_(options) {
  options.Check();
  taps_ = MakeGaussianTaps(options.sigma_px, options.truncation_error, options.truncation);
  k0_ = Column(taps_.k0);
  k1_ = Column(taps_.k1);
}

void LocalFilter::FilterFrame(const cv::Mat& image, cv::Rect roi, DescriptorPlanes* out) const {
  if (image.empty() || image.type() != CV_8UC3) {
    throw core::InputError("local appearance: expected an 8-bit 3-channel (BGR) image");
  }
  const cv::Rect whole(0, 0, image.cols, image.rows);
  roi &= whole;
  if (roi.empty()) {
    throw core::InputError("local appearance: the region of interest is outside the image");
  }
  const int margin = taps_.m - 1;
  const cv::Rect grown =
      cv::Rect(roi.x - margin, roi.y - margin, roi.width + 2 * margin, roi.height + 2 * margin) &
      whole;

  // YCbCr (eq. 2.6) over the grown region, at its place in full-size buffers.
  const auto c = options_.colour.Matrix();
  const float m00 = c[0][0], m01 = c[0][1], m02 = c[0][2], m10 = c[1][0], m11 = c[1][1],
              m12 = c[1][2], m20 = c[2][0], m21 = c[2][1], m22 = c[2][2];
  // Exactly the image's size (no-op when unchanged): the filters read beyond the roi into
  // this buffer and mirror at its border, which must be the image's.
  std::array<cv::Mat, 3>& ycc = out->ycc_buffer;
  for (cv::Mat& plane : ycc) plane.create(image.rows, image.cols, CV_32F);
  for (int y = grown.y; y < grown.y + grown.height; ++y) {
    const std::uint8_t* bgr = image.ptr<std::uint8_t>(y) + 3 * grown.x;
    float* py = ycc[0].ptr<float>(y) + grown.x;
    float* pb = ycc[1].ptr<float>(y) + grown.x;
    float* pr = ycc[2].ptr<float>(y) + grown.x;
    for (int x = 0; x < grown.width; ++x, bgr += 3) {
      const float b = bgr[0], g = bgr[1], r = bgr[2];
      py[x] = m00 * r + m01 * g + m02 * b;
      pb[x] = m10 * r + m11 * g + m12 * b;
      pr[x] = m20 * r + m21 * g + m22 * b;
    }
  }

  // Eq. 2.8: Y*Gx, Y*Gy, Cb*G0, Cb*Gx, Cb*Gy, Cr*G0, Cr*Gx, Cr*Gy; Gx = k1(x) k0(y),
  // Gy = k0(x) k1(y), G0 = k0(x) k0(y), separable.
  out->roi = roi;
  for (int k = 0; k < kDescriptorSize; ++k)
    out->planes[k] = View(out->plane_buffer[k], roi.height, roi.width);
  struct Pass {
    int channel;
    const cv::Mat* kx;
    const cv::Mat* ky;
  };
  const std::array<Pass, kDescriptorSize> passes = {{{0, &k1_, &k0_},
                                                     {0, &k0_, &k1_},
                                                     {1, &k0_, &k0_},
                                                     {1, &k1_, &k0_},
                                                     {1, &k0_, &k1_},
                                                     {2, &k0_, &k0_},
                                                     {2, &k1_, &k0_},
                                                     {2, &k0_, &k1_}}};
  for (int k = 0; k < kDescriptorSize; ++k) {
    const cv::Mat source = ycc[passes[k].channel](roi);
    cv::sepFilter2D(source, out->planes[k], CV_32F, *passes[k].kx, *passes[k].ky, cv::Point(-1, -1),
                    0, cv::BORDER_REFLECT_101);
  }
}

int SampleDescriptors(const DescriptorPlanes& planes, const float* uv, int count, float* out) {
  const int w = planes.roi.width, h = planes.roi.height;
  int clamped = 0;
  for (int p = 0; p < count; ++p) {
    float x = uv[2 * p] - planes.roi.x, y = uv[2 * p + 1] - planes.roi.y;
    if (!(x >= 0 && x <= w - 1 && y >= 0 && y <= h - 1)) {
      ++clamped;
      x = std::isnan(x) ? 0.f : std::clamp(x, 0.f, static_cast<float>(w - 1));
      y = std::isnan(y) ? 0.f : std::clamp(y, 0.f, static_cast<float>(h - 1));
    }
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const float fx = x - x0, fy = y - y0;
    const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
    float* d = out + kDescriptorSize * p;
    for (int k = 0; k < kDescriptorSize; ++k) {
      const cv::Mat& m = planes.planes[k];
      const float* r0 = m.ptr<float>(y0);
      const float* r1 = m.ptr<float>(y1);
      d[k] = w00 * r0[x0] + w01 * r0[x1] + w10 * r1[x0] + w11 * r1[x1];
    }
  }
  return clamped;
}

}  // namespace plavis::tracker
