// The names of the level policies (stimuli/audio/level_policy.h), written out by hand.
#include "stimuli/audio/level_policy.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// The names a design and the manifest use (docs/STIMULI.md, "Design"), written out by hand.
TEST(LevelPolicy, NamesAndParsesEveryPolicy) {
  EXPECT_EQ(LevelPolicyName(LevelPolicy::kSpeechConstant), "speech");
  EXPECT_EQ(LevelPolicyName(LevelPolicy::kNoiseConstant), "noise");
  EXPECT_EQ(LevelPolicyName(LevelPolicy::kMixtureConstant), "mixture");
  EXPECT_EQ(ParseLevelPolicy("speech", "p"), LevelPolicy::kSpeechConstant);
  EXPECT_EQ(ParseLevelPolicy("noise", "p"), LevelPolicy::kNoiseConstant);
  EXPECT_EQ(ParseLevelPolicy("mixture", "p"), LevelPolicy::kMixtureConstant);
  ASSERT_EQ(kLevelPolicies.size(), 3u);
  for (LevelPolicy policy : kLevelPolicies)
    EXPECT_EQ(ParseLevelPolicy(LevelPolicyName(policy), "p"), policy);
}

TEST(LevelPolicy, RefusesOtherNamesNamingTheField) {
  // "speech-constant" is how the mixer's clipping message says it, not a design's name.
  for (const char* bad : {"speech-constant", "", "Speech", "signal"}) {
    try {
      ParseLevelPolicy(bad, "d.json: 'noise.level_policy'");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const core::InputError& e) {
      EXPECT_STREQ(e.what(),
                   "d.json: 'noise.level_policy': expected speech, noise or mixture (the level "
                   "held constant)");
    }
  }
}

}  // namespace
}  // namespace plavis::stimuli
