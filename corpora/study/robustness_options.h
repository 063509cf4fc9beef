#pragma once
// The settings of `plavis tracking robustness` (docs/TRACKING.md, "Robustness curves"): the same
// sentences tracked at a ladder of camera noise, of global illumination gain and of head-motion
// amplitude, for the appearance models of the studied looks.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/random.h"
#include "tracker/appearance/appearance_model.h"
#include "tracker/track/search_stages.h"
#include "tracker/track/texture_residual.h"

namespace plavis::study {

/// The factors of the curves: each is a ladder of levels about an unperturbed reference.
enum class RobustnessFactor { kNoise, kGain, kHeadMotion };
/// "noise_sigma", "gain", "head_motion_mm" (the keys of robustness.json and the TSV).
const char* RobustnessFactorKey(RobustnessFactor factor);
/// The reference level of a factor: σ 0, gain 1, no head motion (0 mm).
double ReferenceLevel(RobustnessFactor factor);
inline constexpr RobustnessFactor kRobustnessFactors[] = {
    RobustnessFactor::kNoise, RobustnessFactor::kGain, RobustnessFactor::kHeadMotion};

struct RobustnessOptions {
  std::filesystem::path out;    ///< the folder to write (atomically)
  std::filesystem::path model;  ///< a model folder with the appearance models of looks × kinds
  std::vector<std::string> looks = {"beads"};
  std::vector<tracker::AppearanceKind> kinds;  ///< default: the four (AllKinds)
  /// The first `sentences` of the thesis's 77.
  int sentences = 2;
  /// Camera noise: σ of the Gaussian noise added to each channel, grey levels (0 … 128).
  std::vector<double> noise_sigmas = {0, 2, 4, 8, 16};
  /// Global illumination: every channel multiplied by the gain (0 < gain ≤ 10).
  std::vector<double> gains = {0.6, 0.8, 1.0, 1.2, 1.4};
  /// Head motion (corpora/speaker/head_motion.h): σ of each translation, mm (0 … 20); the σ of
  /// each rotation angle is head_motion_deg_per_mm times it.
  std::vector<double> head_motion_mm = {0, 1, 2, 4};
  double head_motion_deg_per_mm = 0.5;
  std::uint64_t seed = core::kDefaultSeed;  ///< of the camera noise (FramePerturbation::seed)
  int threads = 2;
  /// The tracker's search (`plavis track`'s --prediction, --coarse-scales, …): its defaults.
  tracker::SearchOptions search;
  /// The texture models' normalisation (`plavis track --texture-normalisation`): its default,
  /// one mean over the face; kTexel for the thesis's per-texel one.
  tracker::TextureNormalisation texture_normalisation = tracker::TextureNormalisation::kFace;
  /// Tests: 1 sentence, the first look, each ladder reduced to its reference and its level
  /// farthest from it.
  bool quick = false;
  bool quiet = false;

  RobustnessOptions();
  /// Throws core::InputError naming the option (--out, --model, --looks, --kinds, --sentences,
  /// --noise-sigmas, --gains, --head-motion-mm, --head-motion-deg-per-mm, --threads).
  void Check() const;
  /// These options with --quick applied and each ladder sorted, without repeats, its
  /// reference level included (the curves start from the unperturbed track).
  RobustnessOptions Effective() const;
  /// The ladder of a factor (as set; Effective() for the one that is run).
  const std::vector<double>& Levels(RobustnessFactor factor) const;
};

/// "0,2,4.5" → the numbers in the order given. Throws core::InputError naming `option` for an
/// empty list or an item that is not a finite number.
std::vector<double> ParseLevels(std::string_view list, std::string_view option);

}  // namespace plavis::study
