#include "stimuli/audio/level_policy.h"

#include <string>

#include "core/error.h"

namespace plavis::stimuli {

std::string_view LevelPolicyName(LevelPolicy policy) {
  switch (policy) {
    case LevelPolicy::kSpeechConstant:
      return "speech";
    case LevelPolicy::kNoiseConstant:
      return "noise";
    case LevelPolicy::kMixtureConstant:
      return "mixture";
  }
  throw core::Error("LevelPolicyName: not a level policy (" +
                    std::to_string(static_cast<int>(policy)) + ")");
}

LevelPolicy ParseLevelPolicy(std::string_view name, std::string_view what) {
  for (LevelPolicy policy : kLevelPolicies)
    if (name == LevelPolicyName(policy)) return policy;
  throw core::InputError(std::string(what) +
                         ": expected speech, noise or mixture (the level held constant)");
}

}  // namespace plavis::stimuli
