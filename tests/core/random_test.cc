// The seeded hashes and mixers against their authors' published values, not against a second
// copy of the same loop: a wrong constant changes every seed derived from a name.
#include "core/random.h"

#include <gtest/gtest.h>

namespace plavis::core {
namespace {

// FNV-1a, 64 bits: the test vectors of Fowler, Noll and Vo's reference code (test_fnv.c,
// fnv1a_64_str: "" is the offset basis itself, "a" and "foobar" two of its strings).
TEST(Fnv1a, MatchesTheReferenceVectors) {
  EXPECT_EQ(kFnv1aBasis, 14695981039346656037ULL);
  EXPECT_EQ(Fnv1a(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a("foobar"), 0x85944171f73967e8ULL);
}

TEST(Fnv1a, ContinuesFromAGivenBasis) {
  // Hashing "foo" then "bar" from where "foo" ended is hashing "foobar".
  EXPECT_EQ(Fnv1a("bar", Fnv1a("foo")), Fnv1a("foobar"));
}

// SplitMix64 seeded with 0: its first output, the state advanced by the golden gamma and
// mixed (Vigna's splitmix64.c, the generator seeding xoshiro: 0xe220a8397b1dcdaf).
TEST(SplitMix64, FirstOutputFromSeedZero) {
  EXPECT_EQ(SplitMix64(0 + kGoldenGamma), 0xe220a8397b1dcdafULL);
}

// The standard fixes mt19937_64 bit for bit: its 10000th output from the default seed is
// 9981545732273789042 ([rand.predef]).
TEST(Rng, IsTheStandardsMersenneTwister) {
  Rng rng;
  for (int i = 1; i < 10000; ++i) rng();
  EXPECT_EQ(rng(), 9981545732273789042ULL);
}

}  // namespace
}  // namespace plavis::core
