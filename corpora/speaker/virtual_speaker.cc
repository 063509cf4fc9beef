// The virtual speaker's construction: the asymmetry drawn from the seed, the rest outer lip
// contours that drive the skin, then the mesh (virtual_speaker_mesh.cc) and the labelled
// points (virtual_speaker_points.cc). Its articulation is in virtual_speaker_articulation.cc.

#include "corpora/speaker/virtual_speaker.h"

#include <algorithm>
#include <memory>

#include "core/random.h"
#include "corpora/speaker/virtual_speaker_anatomy.h"

namespace plavis::speaker {
namespace {

using detail::kContourSamples;

/// The slight asymmetry of a speaker's face, drawn from rng.
detail::Asymmetry DrawAsymmetry(core::Rng& rng) {
  auto sym = [&rng](double a) { return a * (2 * core::UniformUnit(rng) - 1); };
  detail::Asymmetry asym;
  asym.width = sym(0.015);
  asym.nose_x = sym(0.8);
  asym.eye_dy = sym(1.0);
  asym.cheek_dy = sym(1.0);
  asym.jaw_width = sym(0.015);
  return asym;
}

/// The rest outer contours sampled for the skin coupling, and their own jaw weights.
void SampleRestContours(detail::Anatomy& a) {
  for (int lip = 0; lip < 2; ++lip) {
    a.contour0[lip].resize(kContourSamples);
    a.contour_w[lip].resize(kContourSamples);
    for (int k = 0; k < kContourSamples; ++k) {
      const double u = detail::ContourU(k);
      a.contour0[lip][k] = a.lips.Rest(u).outer[lip];
      // The jaw weight is singular at the corners (it takes every value between the lips'
      // there): along each contour take its limit, so that the lips' pull stays continuous.
      const double uc = std::clamp(u, -0.99, 0.99);
      a.contour_w[lip][k] = detail::JawWeight(a.head, a.lips.Rest(uc).outer[lip]);
    }
  }
}

}  // namespace

VirtualSpeaker::VirtualSpeaker(std::uint64_t seed) {
  core::Rng rng(seed);
  auto a = std::make_shared<detail::Anatomy>(DrawAsymmetry(rng));
  SampleRestContours(*a);
  a->BuildMesh();
  a->BuildPoints(rng);
  anatomy_ = std::move(a);
}

const std::vector<tracker::ModelPoint>& VirtualSpeaker::points() const { return anatomy_->points; }

const Mesh& VirtualSpeaker::rest_mesh() const { return anatomy_->rest_mesh; }

}  // namespace plavis::speaker
