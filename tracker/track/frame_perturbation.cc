#include "tracker/track/frame_perturbation.h"

#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "core/text.h"

namespace plavis::tracker {

bool FramePerturbation::Active() const { return noise_sigma > 0 || gain != 1 || offset != 0; }

void FramePerturbation::Check() const {
  if (!std::isfinite(noise_sigma) || noise_sigma < 0 || noise_sigma > 128)
    throw core::InputError(
        core::Format("--noise-sigma: expected a σ from 0 to 128 grey levels, got %g", noise_sigma));
  if (!std::isfinite(gain) || gain <= 0 || gain > 10)
    throw core::InputError(core::Format("--gain: expected a factor > 0 and ≤ 10, got %g", gain));
  if (!std::isfinite(offset) || offset < -255 || offset > 255)
    throw core::InputError(
        core::Format("--offset: expected −255 … 255 grey levels, got %g", offset));
}

namespace {

/// A 64-bit state for cv::RNG from the seed and the frame (splitmix64 of both): neighbouring
/// frames and seeds give unrelated noise.
std::uint64_t FrameState(std::uint64_t seed, int index) {
  const std::uint64_t z =
      core::SplitMix64(seed + core::kGoldenGamma * (static_cast<std::uint64_t>(index) + 1));
  return z != 0 ? z : 1;
}

}  // namespace

FramePerturber::FramePerturber(const FramePerturbation& p) : p_(p) { p.Check(); }

void FramePerturber::Apply(int index, cv::Mat& frame) {
  if (frame.depth() != CV_8U)
    throw core::InputError("frame perturbation: expected an 8-bit frame (CV_8UC3)");
  if (!p_.Active()) return;
  const int type = CV_MAKETYPE(CV_32F, frame.channels());
  frame.convertTo(value_, type, p_.gain, p_.offset);
  if (p_.noise_sigma > 0) {
    // Drawn apart, then added: the noise does not depend on the frame's values.
    noise_.create(frame.size(), type);
    cv::RNG rng(FrameState(p_.seed, index));
    rng.fill(noise_, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(p_.noise_sigma));
    value_ += noise_;
  }
  value_.convertTo(frame, frame.type());  // rounds to nearest and saturates to [0, 255]
}

}  // namespace plavis::tracker
