#include "core/text.h"

#include <gtest/gtest.h>

namespace plavis::core {
namespace {

TEST(ParseDouble, AcceptsWholeNumbersOnly) {
  EXPECT_EQ(ParseDouble("-24"), -24.0);
  EXPECT_EQ(ParseDouble("+6"), 6.0);
  EXPECT_EQ(ParseDouble("1.5e2"), 150.0);
  EXPECT_FALSE(ParseDouble("").has_value());
  EXPECT_FALSE(ParseDouble("6 dB").has_value());
  EXPECT_FALSE(ParseDouble("nan").has_value());
  EXPECT_FALSE(ParseDouble("inf").has_value());
}

TEST(ParseInt, RejectsFractions) {
  EXPECT_EQ(ParseInt("186"), 186);
  EXPECT_FALSE(ParseInt("1.0").has_value());
  EXPECT_FALSE(ParseInt("x").has_value());
}

TEST(Split, KeepsEmptyFields) {
  const auto fields = Split("a\t\tb\t", '\t');
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[0], "a");
  EXPECT_EQ(fields[1], "");
  EXPECT_EQ(fields[2], "b");
  EXPECT_EQ(fields[3], "");
}

TEST(FormatNumber, RoundTrips) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(306), "306");
  EXPECT_EQ(FormatNumber(-2.5), "-2.5");
}

}  // namespace
}  // namespace plavis::core
