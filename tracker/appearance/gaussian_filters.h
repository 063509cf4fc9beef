#pragma once
// The local appearance of a 3D point (thesis section 2.3.1): colour receptive fields, i.e. the
// image in YCbCr (eq. 2.6-2.7) convolved with the Gaussian derivatives of order 0 and 1
// (eq. 2.3-2.4, truncated by footnote 27's rule), read at the point's projection (eq. 2.8).
//
// Runtime use (the tracker, once per frame): FilterFrame() over the face's bounding box into
// preallocated planes, then SampleDescriptors() at the projected points for every evaluation
// of the cost (allocation-free).

#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

namespace plavis::tracker {

/// How the filters are truncated (footnote 27): n = 2m − 1 taps, m the smallest integer > 2
/// with tail(m) ≤ 1 − sqrt(1 − e) (the 1D share of a 2D truncation error e).
enum class TruncationRule {
  /// The thesis's form, tail(m) = erfc((m − 1) / σ). (Literally so; the mass of a Gaussian of
  /// standard deviation σ beyond ±(m − 1) is erfc((m − 1) / (σ √2)): the thesis's form cuts at
  /// about 3.2 σ instead of 4.6 σ for e = 1e-5.)
  kThesis,
  /// tail(m) = erfc((m − 1) / (σ √2)): the true mass of the Gaussian outside the support.
  kGaussianMass,
};

/// Smallest m > 2 with tail(m) ≤ 1 − sqrt(1 − e) (footnote 27). Throws InputError for σ ≤ 0,
/// e outside (0, 1) or non-finite values.
int FilterHalfSize(double sigma, double e, TruncationRule rule = TruncationRule::kThesis);

/// The 1D taps of eq. 2.3-2.5 as CORRELATION kernels (what cv::sepFilter2D and cv::filter2D
/// apply: out(x) = Σ_i k(i) f(x + i)), tap i ∈ [−(m − 1), m − 1] stored at index i + m − 1.
/// The thesis's normalisations hold literally for them and give the correct response to
/// polynomial signals (footnote 25):
///   k0(i) = A0 exp(−i² / 2σ²),            Σ k0(i) = 1             → k0 ⋆ 1 = 1
///   k1(i) = A1 (i / σ²) k0(i),             Σ i k1(i) = 1           → k1 ⋆ x = 1 (= d/dx x)
///   k2(i) = A2 ((i² − σ²) / σ⁴) k0(i),     Σ (i² / 2) k2(i) = 1    → (k2 ⋆ x²)(0) = 2
/// (the thesis writes g1(n) = A1 (−n / σ²) g0(n), the derivative of the Gaussian as a
/// CONVOLUTION kernel; k1 is its mirror image, with the same A1 = σ² / Σ i² k0(i) > 0.)
struct GaussianTaps {
  double sigma = 0;
  int m = 0;  ///< half size: n = 2m − 1 taps
  std::vector<double> k0, k1, k2;
  int size() const { return 2 * m - 1; }
};

/// The taps for σ (pixels) and truncation error e. Throws InputError as FilterHalfSize.
GaussianTaps MakeGaussianTaps(double sigma, double e = 1e-5,
                              TruncationRule rule = TruncationRule::kThesis);

/// RGB → YCbCr of eq. 2.6 for the luminance weights aR, aG, aB (aR + aG + aB = 1); no offset
/// on Cb and Cr (they are 0 for grey).
struct ColourWeights {
  double a_r = 0.2220, a_g = 0.7067, a_b = 0.0713;  ///< the thesis's values (eq. 2.6)
  /// Rows Y, Cb, Cr; columns R, G, B (eq. 2.6; eq. 2.7 prints it rounded to 4 digits).
  std::array<std::array<double, 3>, 3> Matrix() const;
  /// Throws core::InputError unless each weight is in (0, 1) and they sum to 1 within 1e-6.
  void Check() const;
};

/// The descriptor's eight components (eq. 2.8), in this order.
inline constexpr int kDescriptorSize = 8;
inline const std::array<const char*, kDescriptorSize> kDescriptorNames = {
    "Y_Gx", "Y_Gy", "Cb_G0", "Cb_Gx", "Cb_Gy", "Cr_G0", "Cr_Gx", "Cr_Gy"};

struct LocalFilterOptions {
  /// σ0 in pixels of the analysed image (section 2.3.1.4). The thesis's 5.4174 px is for its
  /// close "teleconference" framing; LocalAppearanceSigma() scales it to another camera.
  double sigma_px = 5.4174;
  double truncation_error = 1e-5;  ///< e of footnote 27
  TruncationRule truncation = TruncationRule::kThesis;
  ColourWeights colour;
  /// Throws core::InputError naming the option at fault and what is expected.
  void Check() const;
};

/// σ0 for a camera whose scale at the face is `px_per_mm`: the thesis's 5.4174 px times
/// px_per_mm / reference_px_per_mm (section 2.5: "multiply the scale by the ratio of the
/// resolutions"). The thesis does not give the px/mm of its teleconference framing; the
/// project takes 3 px/mm, the scale of the virtual studio's teleconference view
/// (speaker::TeleconferenceView), which reproduces that framing (docs/APPEARANCE.md).
inline constexpr double kThesisSigmaPx = 5.4174;
inline constexpr double kThesisTeleconferencePxPerMm = 3.0;
double LocalAppearanceSigma(double px_per_mm,
                            double reference_px_per_mm = kThesisTeleconferencePxPerMm);

/// The eight filtered planes of one frame over a region of interest (the face's bounding box).
/// Reused from frame to frame: the buffers are allocated for the largest image seen and the
/// planes are views into them, so that a frame of the same or a smaller size allocates nothing
/// in plavis's code (OpenCV's filter engine keeps its own row buffers).
struct DescriptorPlanes {
  cv::Rect roi;  ///< in image pixels; plane pixel (x, y) is image pixel (roi.x + x, roi.y + y)
  std::array<cv::Mat, kDescriptorSize> planes;  ///< CV_32F, roi.size(), order of eq. 2.8
  /// Scratch: Y, Cb, Cr of the whole image's size, written only over the roi grown by the
  /// filter's half size (at the same position, so that the filters read the true neighbours
  /// of the roi's pixels and mirror only at the image's border); and the planes' buffers.
  std::array<cv::Mat, 3> ycc_buffer;
  std::array<cv::Mat, kDescriptorSize> plane_buffer;
};

/// The filters of one scale, ready for frames.
class LocalFilter {
 public:
  /// Throws InputError for invalid options.
  explicit LocalFilter(const LocalFilterOptions& options = {});

  /// Converts `image` (CV_8UC3 in OpenCV's BGR order, as cv::imread and cv::VideoCapture give
  /// it) to YCbCr over `roi` grown by m − 1 pixels (clipped to the image), and fills
  /// out->planes with the eight responses of eq. 2.8 over `roi` (clipped to the image). Pixels
  /// within m − 1 of the image's border see a mirrored image (cv::BORDER_REFLECT_101); inside,
  /// the responses are those of the whole image. Throws InputError for an image that is not
  /// CV_8UC3 or a roi that does not meet the image.
  void FilterFrame(const cv::Mat& image, cv::Rect roi, DescriptorPlanes* out) const;

  const GaussianTaps& taps() const { return taps_; }
  const LocalFilterOptions& options() const { return options_; }

 private:
  LocalFilterOptions options_;
  GaussianTaps taps_;
  cv::Mat k0_, k1_;  // CV_32F column vectors
};

/// Bilinear samples of the eight planes at `count` points `uv` (u0 v0 u1 v1 …, image pixels,
/// pixel centres at integers) into `out` (8 × count floats, point-major: the 8 components of
/// point 0, then of point 1, …). A point outside the planes is read at the nearest point of
/// the planes (clamped). Returns the number of such clamped points. No allocation.
int SampleDescriptors(const DescriptorPlanes& planes, const float* uv, int count, float* out);

}  // namespace plavis::tracker
