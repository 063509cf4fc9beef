// The names of the noise kinds (stimuli/audio/noise_kind.h), written out by hand.
#include "stimuli/audio/noise_kind.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// The names a design and the manifest use (docs/STIMULI.md, "Design"), written out by hand.
TEST(NoiseKind, NamesAndParsesEveryKind) {
  EXPECT_EQ(NoiseKindName(NoiseKind::kWhite), "white");
  EXPECT_EQ(NoiseKindName(NoiseKind::kSpeechShaped), "speech-shaped");
  EXPECT_EQ(ParseNoiseKind("white", "noise.kind"), NoiseKind::kWhite);
  EXPECT_EQ(ParseNoiseKind("speech-shaped", "noise.kind"), NoiseKind::kSpeechShaped);
  ASSERT_EQ(kNoiseKinds.size(), 2u);
  for (NoiseKind kind : kNoiseKinds) EXPECT_EQ(ParseNoiseKind(NoiseKindName(kind), "k"), kind);
}

TEST(NoiseKind, RefusesOtherNamesNamingTheField) {
  for (const char* bad : {"pink", "", "White", "speech_shaped", "white "}) {
    try {
      ParseNoiseKind(bad, "d.json: 'noise.kind'");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const core::InputError& e) {
      EXPECT_STREQ(e.what(), "d.json: 'noise.kind': expected white or speech-shaped");
    }
  }
}

}  // namespace
}  // namespace plavis::stimuli
