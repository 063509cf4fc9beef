#pragma once
// A perturbation of the analysed frames, for robustness studies (docs/TRACKING.md, "Robustness
// curves"): camera noise and a global change of illumination applied to every decoded frame
// before the tracker analyses it, as a worse camera or a darker or brighter room would give.
//
//   out = saturate_8bit(round(gain · in + offset + n)),   n ~ N(0, noise_sigma²)
//
// per pixel and per channel (R, G, B), independently; the noise is drawn by OpenCV's cv::RNG
// (cv::RNG::fill, NORMAL) seeded from (seed, frame index), so that the same seed gives the same
// frames whatever the thread and the order in which frames are read. Values are clipped to
// [0, 255] as a camera's saturation does.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "core/random.h"

namespace plavis::tracker {

struct FramePerturbation {
  double noise_sigma = 0;  ///< σ of the additive Gaussian noise, grey levels (0 … 128)
  double gain = 1;         ///< multiplies every channel value (0 < gain ≤ 10)
  double offset = 0;       ///< added to every channel value, grey levels (−255 … 255)
  std::uint64_t seed = core::kDefaultSeed;  ///< of the noise (with the frame index)
  /// Whether frames are changed at all (σ > 0, gain ≠ 1 or offset ≠ 0).
  bool Active() const;
  /// Throws core::InputError naming the option at fault (--noise-sigma, --gain, --offset) and
  /// what is expected.
  void Check() const;
};

/// Applies a FramePerturbation to the frames of one video, keeping its buffers between frames.
/// One thread.
class FramePerturber {
 public:
  /// Throws core::InputError (FramePerturbation::Check's message) for an invalid `p`.
  explicit FramePerturber(const FramePerturbation& p);
  /// Perturbs frame `index` (0-based) of the video in place. `frame` must be 8-bit (CV_8UC3, or
  /// any number of channels: every channel is treated alike); nothing is done when the
  /// perturbation is not Active(). Throws core::InputError for a frame that is not 8-bit.
  void Apply(int index, cv::Mat& frame);

 private:
  FramePerturbation p_;
  cv::Mat value_, noise_;  // CV_32F buffers of the frame's size
};

}  // namespace plavis::tracker
