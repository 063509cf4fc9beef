#pragma once
// The kinds of masking noise (noise.h) and their names, apart from the generators so that what
// names a kind (a stimulus-set design, its manifest) needs only core.

#include <array>
#include <string_view>

namespace plavis::stimuli {

/// The masking noise of a stimulus set (a design's `noise.kind`).
enum class NoiseKind {
  kWhite,         ///< WhiteNoise
  kSpeechShaped,  ///< SpeechShapedNoise: the long-term spectrum of the token's speech
};

/// Every NoiseKind, in the order of the designs' documentation.
inline constexpr std::array<NoiseKind, 2> kNoiseKinds = {NoiseKind::kWhite,
                                                         NoiseKind::kSpeechShaped};

/// "white" or "speech-shaped": the name in a design and in the manifest.
std::string_view NoiseKindName(NoiseKind kind);
/// The kind of that name; InputError("<what>: expected white or speech-shaped") otherwise (`what`
/// names the field or option, e.g. core::FieldLocation(file, "noise.kind")).
NoiseKind ParseNoiseKind(std::string_view name, std::string_view what);

}  // namespace plavis::stimuli
