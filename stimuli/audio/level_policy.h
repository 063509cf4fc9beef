#pragma once
// Which level a mixture holds constant across SNRs (MixOptions::policy, mix.h) and the policies'
// names, apart from the mixer so that what names a policy (a stimulus-set design, its manifest)
// needs only core.

#include <array>
#include <string_view>

namespace plavis::stimuli {

/// Which level stays the same across SNRs.
enum class LevelPolicy {
  /// The active speech has RMS `level_dbfs` at every SNR; the noise is set from it. The
  /// default: the speech the participant must identify is equally loud in every stimulus, and
  /// only the noise changes with the SNR, as in the thesis's experiments.
  kSpeechConstant,
  /// The noise has RMS `level_dbfs` at every SNR; the speech is set from it.
  kNoiseConstant,
  /// The whole mixture (lead-in, speech and lead-out) has RMS `level_dbfs`: equal loudness of
  /// the files, the speech getting quieter as the SNR falls.
  kMixtureConstant,
};

/// Every LevelPolicy, in the order of the designs' documentation.
inline constexpr std::array<LevelPolicy, 3> kLevelPolicies = {
    LevelPolicy::kSpeechConstant, LevelPolicy::kNoiseConstant, LevelPolicy::kMixtureConstant};

/// "speech", "noise" or "mixture" (the level held constant): the name in a design
/// (`noise.level_policy`) and in the manifest.
std::string_view LevelPolicyName(LevelPolicy policy);
/// The policy of that name; InputError("<what>: expected speech, noise or mixture (the level
/// held constant)") otherwise (`what` names the field or option, e.g.
/// core::FieldLocation(file, "noise.level_policy")).
LevelPolicy ParseLevelPolicy(std::string_view name, std::string_view what);

}  // namespace plavis::stimuli
