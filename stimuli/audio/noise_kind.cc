#include "stimuli/audio/noise_kind.h"

#include <string>

#include "core/error.h"

namespace plavis::stimuli {

std::string_view NoiseKindName(NoiseKind kind) {
  switch (kind) {
    case NoiseKind::kWhite:
      return "white";
    case NoiseKind::kSpeechShaped:
      return "speech-shaped";
  }
  throw core::Error("NoiseKindName: not a noise kind (" + std::to_string(static_cast<int>(kind)) +
                    ")");
}

NoiseKind ParseNoiseKind(std::string_view name, std::string_view what) {
  for (NoiseKind kind : kNoiseKinds)
    if (name == NoiseKindName(kind)) return kind;
  throw core::InputError(std::string(what) + ": expected white or speech-shaped");
}

}  // namespace plavis::stimuli
