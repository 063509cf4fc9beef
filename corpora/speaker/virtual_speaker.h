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
#include "tracker/model/shape_model.h"

namespace plavis::speaker {

/// The world's articulatory controls. They are NOT the model's parameters (jaw1 ... lar1): the
/// model is learned from the recordings, and its parameters are checked against these.
struct Controls {
  double jaw_open_deg = 0;  ///< jaw rotation about the condylar axis, degrees (0 = teeth together)
  double jaw_protrusion_mm = 0;  ///< jaw forward (+) / retracted (−)
  double lip_rounding = 0;  ///< −1 spread ([i]) … 0 neutral … +1 rounded ([u]); also protrudes
  double lip_protrusion_mm = 0;   ///< protrusion on top of the rounding's own ([S Z])
  double lower_lip_raise_mm = 0;  ///< lower lip up (+), e.g. against the upper incisors for [f v]
  double upper_lip_raise_mm = 0;  ///< upper lip up (+)
  double smile = 0;               ///< 0 … 1: corners and cheeks up and back
  double larynx_mm = 0;           ///< larynx up (+) / down (−)
};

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
  struct Anatomy;
  std::shared_ptr<const Anatomy> anatomy_;
};

/// The articulatory target of a viseme: a vowel ("a", "e~"), a VCV ("ibi", "ufu"), "rest" or
/// "preph" (SAMPA labels; thesis section 1.2, docs/SPEAKER.md). Throws InputError for an unknown
/// phoneme.
Controls TargetOf(std::string_view viseme);

/// The 68 visemes of the model build (14 vowels and 54 VCV consonants, mostly in the contexts
/// i, a, u; thesis section 1.5): the 14 vowels, then the 18 consonants in [iCi], [aCa], [uCu].
std::vector<std::string> ThesisVisemes();

/// The phonemes TargetOf knows (SAMPA): the 14 vowels and the 18 consonants of the corpus,
/// then those of running speech: the schwa @, the semi-vowels j w H, the nasals J N (added).
const std::vector<std::string>& KnownPhonemes();

/// How the articulation treats a phoneme in time (utterance.h): vowels (with the schwa) and
/// semi-vowels reach their own target; consonants the target of their VCV context.
enum class PhonemeClass { kVowel, kSemivowel, kConsonant };
/// The class of a phoneme of KnownPhonemes(); nullopt for anything else.
std::optional<PhonemeClass> ClassOf(std::string_view phoneme);
/// The vowel whose context a vowel or semi-vowel gives a neighbouring consonant: itself for a
/// vowel, i u y for j w H (the semi-vowel's vowel). Throws InputError otherwise.
std::string ContextVowel(std::string_view phoneme);

}  // namespace plavis::speaker
