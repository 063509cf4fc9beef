#include "analysis/confusion.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

TEST(CountTable, ReadsThesisOrientationAsStimulusRows) {
  // Table 5.3, condition plf: the thesis prints stimuli as columns.
  const auto m = ReadCountTable(testing::TestData("thesis/thesis-table5.3-plf.tsv").string(),
                                Orientation::kStimuliAsColumns);
  ASSERT_EQ(m.stimuli.size(), 10u);
  ASSERT_EQ(m.responses.size(), 10u);
  EXPECT_EQ(m.stimuli[0], "b");
  EXPECT_EQ(m.stimuli[9], "R");
  // Stimulus v (thesis column 3) answered b 41 times (thesis row b, column v).
  EXPECT_EQ(m.counts(m.StimulusIndex("v"), m.ResponseIndex("b")), 41);
  // Stimulus z answered g 57 times.
  EXPECT_EQ(m.counts(m.StimulusIndex("z"), m.ResponseIndex("g")), 57);
  // Each stimulus was presented 306 times (17 participants × 3 vowels × 6 SNRs).
  for (Eigen::Index i = 0; i < m.counts.rows(); ++i) EXPECT_EQ(m.counts.row(i).sum(), 306);
}

TEST(CountTable, RoundTripsInBothOrientations) {
  const std::string text = "stimulus\\response\tb\td\tx\nb\t3\t1\t0\nd\t0\t2.5\t4\n";
  const auto m = ParseCountTable(text, "t.tsv", Orientation::kStimuliAsRows);
  EXPECT_EQ(FormatCountTable(m, Orientation::kStimuliAsRows), text);
  EXPECT_EQ(FormatCountTable(m, Orientation::kStimuliAsColumns),
            "response\\stimulus\tb\td\nb\t3\t0\nd\t1\t2.5\nx\t0\t4\n");
}

TEST(CountTable, NamesFileLineAndColumnOfABadCell) {
  const std::string text = "# comment\nr\\s\tb\td\nb\t3\t1\nd\t0\tmany\n";
  try {
    ParseCountTable(text, "bad.tsv", Orientation::kStimuliAsRows);
    FAIL() << "expected an error";
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "bad.tsv:4: column 'd': expected a non-negative count, got 'many'");
  }
}

TEST(CountTable, RejectsRaggedRowsAndDuplicates) {
  EXPECT_THROW(ParseCountTable("x\ta\tb\na\t1\n", "t", Orientation::kStimuliAsRows),
               core::InputError);
  EXPECT_THROW(ParseCountTable("x\ta\ta\na\t1\t2\n", "t", Orientation::kStimuliAsRows),
               core::InputError);
  EXPECT_THROW(ParseCountTable("x\ta\tb\na\t1\t-2\n", "t", Orientation::kStimuliAsRows),
               core::InputError);
  EXPECT_THROW(ParseCountTable("# only a comment\n", "t", Orientation::kStimuliAsRows),
               core::InputError);
}

TEST(SquareTable, RequiresMatchingLabels) {
  const auto sq = ParseSquareTable("\ta\tb\na\t0\t0.5\nb\t0.5\t0\n", "d.tsv");
  EXPECT_EQ(sq.labels, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(sq.values(0, 1), 0.5);
  EXPECT_THROW(ParseSquareTable("\ta\tb\nb\t0\t1\na\t1\t0\n", "d.tsv"), core::InputError);
}

}  // namespace
}  // namespace plavis::analysis
