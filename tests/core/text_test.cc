#include "core/text.h"

#include "core/error.h"
#include "core/json.h"
#include "tests/test_util.h"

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

#include "core/line_reader.h"

namespace plavis::core {
namespace {

// Every position of a tab inside and across 8-byte words, and bytes next to tabs that a
// borrow-propagating zero test would confuse (0x08 after a tab, 0x01).
TEST(FieldSplitter, FindsEveryTabWhateverItsPosition) {
  FieldSplitter splitter(Delimiter::kTab);
  std::vector<std::string_view> fields;
  for (std::size_t length = 0; length < 24; ++length) {
    for (std::size_t tab = 0; tab < length; ++tab) {
      std::string line(length, 'a');
      line[tab] = '\t';
      if (tab + 1 < length) line[tab + 1] = '\x08';
      ASSERT_TRUE(splitter.Split(line, fields, nullptr));
      ASSERT_EQ(fields.size(), 2u) << length << " " << tab;
      EXPECT_EQ(fields[0].size(), tab);
      EXPECT_EQ(fields[1].size(), length - tab - 1);
    }
  }
  ASSERT_TRUE(splitter.Split("\x01\t\x08\x09\x0a\t", fields, nullptr));
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[0], "\x01");
  EXPECT_EQ(fields[1], "\x08");
  EXPECT_EQ(fields[2], "\x0a");
  EXPECT_EQ(fields[3], "");
}

TEST(FieldSplitter, CsvQuoting) {
  FieldSplitter splitter(Delimiter::kComma);
  std::vector<std::string_view> fields;
  std::string error;
  ASSERT_TRUE(splitter.Split("a,\"b, \"\"c\"\"\",,d", fields, &error));
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[1], "b, \"c\"");
  EXPECT_EQ(fields[2], "");
  EXPECT_FALSE(splitter.Split("a,\"open", fields, &error));
  EXPECT_NE(error.find("unterminated"), std::string::npos);
}

}  // namespace
}  // namespace plavis::core

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace plavis::core {
namespace {

// A 4 KiB buffer (the minimum) against lines longer than it, CRLF ends and no final newline.
TEST(LineReader, LinesAcrossBufferRefills) {
  const plavis::testing::TempDir tmp;
  const auto path = tmp / "line-reader-test.txt";
  const std::string long_line(10000, 'x');
  {
    std::ofstream out(path, std::ios::binary);
    out << "first\r\n" << long_line << "\n\nlast";
  }
  LineReader reader(path.string(), 16);
  std::string_view line;
  ASSERT_TRUE(reader.Next(line));
  EXPECT_EQ(line, "first");
  ASSERT_TRUE(reader.Next(line));
  EXPECT_EQ(line, long_line);
  ASSERT_TRUE(reader.Next(line));
  EXPECT_EQ(line, "");
  ASSERT_TRUE(reader.Next(line));
  EXPECT_EQ(line, "last");
  EXPECT_EQ(reader.line_number(), 4);
  EXPECT_FALSE(reader.Next(line));
  EXPECT_THROW(LineReader("/nonexistent/plavis.tsv"), InputError);
}

// The byte sequences of RFC 3629's table (section 4), written out by hand.
TEST(IsValidUtf8, AcceptsWellFormedSequencesAndRefusesTheOthers) {
  EXPECT_TRUE(IsValidUtf8(""));
  EXPECT_TRUE(IsValidUtf8("sim-P01 nil"));
  EXPECT_TRUE(IsValidUtf8("\xC3\xA9t\xC3\xA9"));  // "été", U+00E9 twice
  EXPECT_TRUE(IsValidUtf8("\xE2\x82\xAC"));       // U+20AC, three bytes
  EXPECT_TRUE(IsValidUtf8("\xF0\x9F\x98\x80"));   // U+1F600, four bytes
  EXPECT_TRUE(IsValidUtf8("\xF4\x8F\xBF\xBF"));   // U+10FFFF, the last code point
  EXPECT_FALSE(IsValidUtf8("\xE9t\xE9"));         // Latin-1 "été"
  EXPECT_FALSE(IsValidUtf8("\x80"));              // a continuation byte first
  EXPECT_FALSE(IsValidUtf8("\xC3"));              // cut after the lead byte
  EXPECT_FALSE(IsValidUtf8("\xE2\x82"));          // cut inside three bytes
  EXPECT_FALSE(IsValidUtf8("\xC0\xAF"));          // overlong '/'
  EXPECT_FALSE(IsValidUtf8("\xE0\x80\xAF"));      // overlong '/', three bytes
  EXPECT_FALSE(IsValidUtf8("\xED\xA0\x80"));      // U+D800, a surrogate
  EXPECT_FALSE(IsValidUtf8("\xF4\x90\x80\x80"));  // U+110000, past the last
  EXPECT_FALSE(IsValidUtf8("\xF5\x80\x80\x80"));  // F5 never starts a sequence
  EXPECT_FALSE(IsValidUtf8("\xC3\x28"));          // a lead byte, then ASCII
}

TEST(ParseJson, NamesTheSourceAndTheLineOfEveryFailure) {
  EXPECT_EQ(ParseJson("{\"a\": [1, 2]}", "x.json")["a"][1], 2);
  const auto message = [](std::string_view text) {
    try {
      ParseJson(text, "design.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A syntax error on the third line.
  EXPECT_EQ(message("{\n\"a\": 1,\n\"b\": }").rfind("design.json:3: invalid JSON", 0), 0u)
      << message("{\n\"a\": 1,\n\"b\": }");
  // A number no double holds: nlohmann throws out_of_range, not parse_error (was uncaught).
  EXPECT_EQ(message("{\"seed\": 1e999}").rfind("design.json: invalid JSON", 0), 0u)
      << message("{\"seed\": 1e999}");
}

// A small regular file gets a buffer of its own size: still read whole, and it grows when the
// file has grown after it was opened.
TEST(LineReader, ReadsAFileThatGrowsAfterItWasOpened) {
  const plavis::testing::TempDir tmp;
  const auto path = tmp / "line-reader-grow.txt";
  { std::ofstream(path) << "a\n"; }
  LineReader reader(path.string());
  { std::ofstream(path, std::ios::app) << std::string(10000, 'x') << "\nlast\n"; }
  std::string_view line;
  ASSERT_TRUE(reader.Next(line));
  EXPECT_EQ(line, "a");
  ASSERT_TRUE(reader.Next(line));
  EXPECT_EQ(line.size(), 10000u);
  ASSERT_TRUE(reader.Next(line));
  EXPECT_EQ(line, "last");
  EXPECT_FALSE(reader.Next(line));
}

}  // namespace
}  // namespace plavis::core
