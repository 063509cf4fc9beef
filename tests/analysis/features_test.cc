#include "analysis/features.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

using plavis::testing::kFewRoundings;
using plavis::testing::kROverTable;

FeatureTable French() {
  return FeatureTable::Read(testing::TestData("../../corpora/data/consonants-fr.tsv").string());
}

ConfusionMatrix Thesis(const std::string& condition) {
  return ReadCountTable(testing::TestData("thesis/thesis-table5.3-" + condition + ".tsv").string(),
                        Orientation::kStimuliAsColumns);
}

TEST(FeatureTable, ReadsTheFrenchInventory) {
  const FeatureTable t = French();
  EXPECT_EQ(t.features(), (std::vector<std::string>{"voicing", "nasality", "manner", "place"}));
  EXPECT_EQ(t.ClassOf("Z", "place"), "postalveolar");
  EXPECT_EQ(t.ClassOf("m", "nasality"), "nasal");
  EXPECT_TRUE(t.Contains("R"));
  EXPECT_FALSE(t.Contains("x"));
  // The ten voiced consonants of experiment I come in the thesis's order b m v d n l z Z g R.
  std::vector<std::string> voiced;
  for (const auto& l : t.labels()) {
    if (t.ClassOf(l, "voicing") == "voiced" && l != "D") voiced.push_back(l);
  }
  EXPECT_EQ(voiced, (std::vector<std::string>{"b", "m", "v", "d", "n", "l", "z", "Z", "g", "R"}));
}

TEST(FeatureTable, NamesLineOfBadRows) {
  try {
    FeatureTable::Parse("label\tvoicing\nb\tvoiced\nb\tvoiced\n", "f.tsv");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "f.tsv:3: column 'label': duplicate label 'b'");
  }
  EXPECT_THROW(FeatureTable::Parse("name\tvoicing\nb\tvoiced\n", "f.tsv"), core::InputError);
  EXPECT_THROW(FeatureTable::Parse("label\tvoicing\nb\n", "f.tsv"), core::InputError);
}

// Collapsing by hand: stimuli {b, m}, responses {b, m}; counts b→(3 b, 1 m), m→(2 b, 2 m).
// Nasality: b oral, m nasal: the collapsed matrix is the same 2×2 in class order (oral, nasal).
// Place: both bilabial: a 1×1 matrix of 8, so H(s) = 0 and T is null.
TEST(Features, CollapseByHand) {
  const FeatureTable t = French();
  ConfusionMatrix m = ConfusionMatrix::Zero({"b", "m"}, {"b", "m"});
  m.counts << 3, 1, 2, 2;
  const ConfusionMatrix nasal = CollapseByFeature(m, t, "nasality");
  EXPECT_EQ(nasal.stimuli, (std::vector<std::string>{"oral", "nasal"}));
  EXPECT_EQ(nasal.counts(0, 0), 3);
  EXPECT_EQ(nasal.counts(1, 0), 2);
  const ConfusionMatrix place = CollapseByFeature(m, t, "place");
  ASSERT_EQ(place.counts.size(), 1);
  EXPECT_EQ(place.counts(0, 0), 8);
  EXPECT_FALSE(ComputeMeasures(place).T.has_value());
}

// Expected T per feature from tests/r/measures.R (classes written out in R independently).
TEST(Features, ThesisPlfMatchesR) {
  const auto result = TransmissionByFeature(Thesis("plf"), French());
  ASSERT_EQ(result.size(), 4u);
  EXPECT_EQ(result[0].feature, "voicing");
  EXPECT_FALSE(result[0].measures.T.has_value());  // every consonant of experiment I is voiced
  EXPECT_NE(result[0].measures.T.reason.find("one class"), std::string::npos);
  EXPECT_NEAR(*result[1].measures.T.value, 0.49615105424535, kROverTable);   // nasality
  EXPECT_NEAR(*result[2].measures.T.value, 0.510601920205211, kROverTable);  // manner
  EXPECT_NEAR(*result[3].measures.T.value, 0.47577411554584, kROverTable);   // place
}

TEST(SumbyPollack, ByHandAndOnTheThesisMatrices) {
  // (0.6 - 0.2) / (1 - 0.2) = 0.5
  EXPECT_NEAR(*SumbyPollack(Measured::Of(0.6), Measured::Of(0.2)).value, 0.5, kFewRoundings);
  EXPECT_FALSE(SumbyPollack(Measured::Of(1), Measured::Of(1)).has_value());
  EXPECT_FALSE(SumbyPollack(Measured::Null("x"), Measured::Of(0.3)).has_value());
  // Pooled over the whole of table 5.3 (tests/r/measures.R).
  const Measured nil = ComputeMeasures(Thesis("nil")).T;
  EXPECT_NEAR(*SumbyPollack(ComputeMeasures(Thesis("natural")).T, nil).value, 0.558595962935385,
              kROverTable);
  EXPECT_NEAR(*SumbyPollack(ComputeMeasures(Thesis("plf")).T, nil).value, 0.331062981823996,
              kROverTable);
}

}  // namespace
}  // namespace plavis::analysis
