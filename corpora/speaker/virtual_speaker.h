#pragma once
// The embedded virtual speaker: a simulated person whose face the virtual studio films, so that
// plavis runs and is tested with no recordings at all. It is "the world": its articulation is
// its own nonlinear physics, never the learned shape model (tracker/), which only approximates
// it from recordings, as with a real person. Millimetres, skull frame of the thesis (origin at
// the lower junction of the upper incisors, x to the speaker's left, y up, z out of the face).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/random.h"
#include "corpora/speaker/controls.h"
#include "corpora/speaker/phoneme_targets.h"  // TargetOf, ThesisVisemes, KnownPhonemes, ...
#include "tracker/model/shape_model.h"

namespace plavis::speaker {

namespace detail {
struct Anatomy;  // virtual_speaker_anatomy.h
}  // namespace detail

/// What a mesh triangle is made of, for renderers (added to the interface by the speaker
/// implementation: the studio colours and shades by it).
enum class Material : std::uint8_t {
  kSkin,
  kLip,    ///< red of the lips (between the outer and inner lip contours)
  kMouth,  ///< mouth interior (cavity behind the lips)
  kTeeth,
  kSclera,  ///< white of the eye
  kIris,
  kPupil,
  kNostril,
  kBrow,  ///< eyebrow hair
  kHair,  ///< scalp hair
};

/// A triangle mesh (positions in mm, triangles indexing them, counter-clockwise seen from
/// outside).
struct Mesh {
  Eigen::Matrix3Xd vertices;
  std::vector<std::array<int, 3>> triangles;
  std::vector<Material> materials;  ///< one per triangle (added; empty means all skin)
};

/// The speaker's geometry for one posture.
struct Posture {
  Eigen::Matrix3Xd points;   ///< one column per point of VirtualSpeaker::points()
  Eigen::Matrix3Xd normals;  ///< outward unit surface normal at each point
  Mesh mesh;                 ///< the skin surface (eyes, teeth and mouth interior included)
};

class VirtualSpeaker {
 public:
  /// Builds the anatomy (deterministic for a given seed: the slight asymmetry and the bead
  /// placement jitter come from it).
  explicit VirtualSpeaker(std::uint64_t seed = core::kDefaultSeed);

  /// Every point the lab labels: beads (≥ 240, groups "bead" + region), the 30 lip points
  /// ("lips" + "upper_lip"/"lower_lip"), LT, the upper-incisor point, rigid points ("rigid").
  const std::vector<tracker::ModelPoint>& points() const;

  /// Geometry for the given controls. `token_seed` adds the token-to-token variability of a
  /// real speaker (small, spatially smooth deviations); 0 gives the canonical posture.
  Posture Articulate(const Controls& controls, std::uint64_t token_seed = 0) const;

  /// The rest posture's mesh.
  const Mesh& rest_mesh() const;

 private:
  std::shared_ptr<const detail::Anatomy> anatomy_;
};

}  // namespace plavis::speaker
