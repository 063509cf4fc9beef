#include "corpora/labels/sampa.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace plavis::corpora {
namespace {

using Phones = std::vector<std::string>;

TEST(Sampa, SplitsMultiCharacterSymbols) {
  EXPECT_EQ(SplitSampa("aZa"), (Phones{"a", "Z", "a"}));
  EXPECT_EQ(SplitSampa("a~ba~"), (Phones{"a~", "b", "a~"}));
  EXPECT_EQ(SplitSampa("9~o~e~"), (Phones{"9~", "o~", "e~"}));
  EXPECT_EQ(SplitSampa("2R9"), (Phones{"2", "R", "9"}));
  EXPECT_EQ(SplitSampa("b o~ Z u R"), (Phones{"b", "o~", "Z", "u", "R"}));
  EXPECT_EQ(SplitSampa(""), Phones{});
}

TEST(Sampa, ClassifiesVowels) {
  EXPECT_TRUE(IsSampaVowel("a~"));
  EXPECT_TRUE(IsSampaVowel("2"));
  EXPECT_FALSE(IsSampaVowel("R"));
  EXPECT_TRUE(IsSampaPhoneme("R"));
  EXPECT_FALSE(IsSampaPhoneme("r"));
  EXPECT_FALSE(IsSampaPhoneme("~"));
}

TEST(Sampa, UnknownSymbolIsAnInputError) {
  try {
    SplitSampa("ara");
    FAIL() << "no error";
  } catch (const core::InputError& error) {
    EXPECT_EQ(std::string(error.what()).substr(0, 50),
              "SAMPA word 'ara': unknown symbol 'r' at position 2");
  }
  try {
    SplitSampa("a\xC9\x94");  // IPA ɔ is not SAMPA
    FAIL() << "no error";
  } catch (const core::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("unknown symbol '\xC9\x94' at position 2"),
              std::string::npos);
  }
  EXPECT_THROW(SplitSampa("~a"), core::InputError);
}

}  // namespace
}  // namespace plavis::corpora
