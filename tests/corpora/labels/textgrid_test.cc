#include "corpora/labels/textgrid.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::corpora {
namespace {

// Written by hand after the long text format Praat saves ("Save as text file...").
constexpr char kLongFormat[] = R"(File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0 
xmax = 0.75 
tiers? <exists> 
size = 2 
item []: 
    item [1]:
        class = "IntervalTier" 
        name = "phones" 
        xmin = 0 
        xmax = 0.75 
        intervals: size = 4 
        intervals [1]:
            xmin = 0 
            xmax = 0.2 
            text = "" 
        intervals [2]:
            xmin = 0.2 
            xmax = 0.35 
            text = "a" 
        intervals [3]:
            xmin = 0.35 
            xmax = 0.425 
            text = "Z" 
        intervals [4]:
            xmin = 0.425 
            xmax = 0.75 
            text = "a ""long""" 
    item [2]:
        class = "TextTier" 
        name = "bursts" 
        xmin = 0 
        xmax = 0.75 
        points: size = 1 
        points [1]:
            number = 0.3625 
            mark = "release" 
)";

// The same content in the short text format ("Save as short text file..."): the same values
// in the same order without labels, after the definition of Praat's text serialisation.
constexpr char kShortFormat[] = R"(File type = "ooTextFile"
Object class = "TextGrid"

0
0.75
<exists>
2
"IntervalTier"
"phones"
0
0.75
4
0
0.2
""
0.2
0.35
"a"
0.35
0.425
"Z"
0.425
0.75
"a ""long"""
"TextTier"
"bursts"
0
0.75
1
0.3625
"release"
)";

void ExpectHandValues(const TextGrid& grid) {
  EXPECT_EQ(grid.xmin, 0.0);
  EXPECT_EQ(grid.xmax, 0.75);
  ASSERT_EQ(grid.tiers.size(), 2u);
  const Tier* phones = grid.Find("phones");
  ASSERT_NE(phones, nullptr);
  EXPECT_TRUE(phones->is_interval);
  ASSERT_EQ(phones->intervals.size(), 4u);
  EXPECT_EQ(phones->intervals[0].text, "");
  EXPECT_EQ(phones->intervals[1].text, "a");
  EXPECT_EQ(phones->intervals[1].xmin, 0.2);
  EXPECT_EQ(phones->intervals[1].xmax, 0.35);
  EXPECT_EQ(phones->intervals[2].text, "Z");
  EXPECT_EQ(phones->intervals[2].xmax, 0.425);
  EXPECT_EQ(phones->intervals[3].text, "a \"long\"");
  EXPECT_EQ(phones->intervals[3].xmax, 0.75);
  const Tier* bursts = grid.Find("bursts");
  ASSERT_NE(bursts, nullptr);
  EXPECT_FALSE(bursts->is_interval);
  ASSERT_EQ(bursts->intervals.size(), 1u);
  EXPECT_EQ(bursts->intervals[0].xmin, 0.3625);
  EXPECT_EQ(bursts->intervals[0].xmax, 0.3625);
  EXPECT_EQ(bursts->intervals[0].text, "release");
  EXPECT_EQ(grid.Find("words"), nullptr);
}

TEST(TextGrid, ReadsLongFormatWrittenByHand) {
  ExpectHandValues(ParseTextGrid(kLongFormat, "hand.TextGrid"));
}

TEST(TextGrid, ReadsShortFormatWrittenByHand) {
  ExpectHandValues(ParseTextGrid(kShortFormat, "short.TextGrid"));
}

TEST(TextGrid, FormatsLongFormatAsPraat) {
  // Formatting the parsed hand-written file gives back the very same text.
  EXPECT_EQ(FormatTextGrid(ParseTextGrid(kLongFormat, "hand.TextGrid")), kLongFormat);
}

TEST(TextGrid, RoundTripsThroughAFile) {
  testing::TempDir dir;
  TextGrid grid;
  grid.xmax = 1.0 / 3.0;  // not a short decimal: the writer must keep all 17 digits
  grid.tiers.push_back({"phones", true, 0, grid.xmax, {{0, 0.1, ""}, {0.1, grid.xmax, "a~"}}});
  grid.tiers.push_back({"marks", false, 0, grid.xmax, {{0.05, 0.05, "x"}, {0.2, 0.2, ""}}});
  WriteTextGrid(dir / "out.TextGrid", grid);
  const TextGrid back = ReadTextGrid(dir / "out.TextGrid");
  EXPECT_EQ(back.xmax, 1.0 / 3.0);
  ASSERT_EQ(back.tiers.size(), 2u);
  EXPECT_EQ(back.tiers[0].intervals[1].text, "a~");
  EXPECT_EQ(back.tiers[0].intervals[1].xmax, 1.0 / 3.0);
  EXPECT_FALSE(back.tiers[1].is_interval);
  EXPECT_EQ(back.tiers[1].intervals[1].xmin, 0.2);
  EXPECT_EQ(FormatTextGrid(back), FormatTextGrid(grid));
}

TEST(TextGrid, ReadsUtf16WithBom) {
  // "ɔ̃" is U+0254 U+0303: in UTF-8 the bytes C9 94 CC 83.
  std::string text = kShortFormat;
  text.replace(text.find("\"Z\""), 3, "\"\xC9\x94\xCC\x83\"");
  std::string utf16le = "\xFF\xFE";
  std::string utf16be = "\xFE\xFF";
  // Re-encode by hand: every character of this text is in the BMP.
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = text[i];
    unsigned code = c;
    if (c >= 0xC0) {
      code = ((c & 0x1F) << 6) | (static_cast<unsigned char>(text[i + 1]) & 0x3F);
      i += 2;
    } else {
      i += 1;
    }
    utf16le.push_back(static_cast<char>(code & 0xFF));
    utf16le.push_back(static_cast<char>(code >> 8));
    utf16be.push_back(static_cast<char>(code >> 8));
    utf16be.push_back(static_cast<char>(code & 0xFF));
  }
  testing::TempDir dir;
  testing::WriteText(dir / "le.TextGrid", utf16le);
  testing::WriteText(dir / "be.TextGrid", utf16be);
  for (const char* name : {"le.TextGrid", "be.TextGrid"}) {
    const TextGrid grid = ReadTextGrid(dir / name);
    ASSERT_NE(grid.Find("phones"), nullptr) << name;
    EXPECT_EQ(grid.Find("phones")->intervals[2].text, "\xC9\x94\xCC\x83") << name;
    EXPECT_EQ(grid.Find("phones")->intervals[3].xmax, 0.75) << name;
  }
}

TEST(TextGrid, ReadsUtf8WithBom) {
  const TextGrid grid = ParseTextGrid(std::string("\xEF\xBB\xBF") + kLongFormat, "bom");
  EXPECT_EQ(grid.tiers.size(), 2u);
}

// The message of the InputError thrown by parsing `text`, or "" if nothing is thrown.
std::string ErrorOf(const std::string& text) {
  try {
    ParseTextGrid(text, "bad.TextGrid");
  } catch (const core::InputError& error) {
    return error.what();
  }
  return "";
}

TEST(TextGrid, ErrorsNameTheFileAndLine) {
  std::string gap = kLongFormat;
  gap.replace(gap.find("xmin = 0.35"), 11, "xmin = 0.36");  // line 24 (counted by hand)
  EXPECT_EQ(ErrorOf(gap),
            "bad.TextGrid:24: tier 'phones', interval 3 starts at 0.36 but the previous one "
            "ends at 0.35 (intervals must follow one another)");
  std::string short_file = kShortFormat;
  short_file.replace(short_file.find("0.2\n\"\""), 3, "\"x\"");  // line 14: a string, not xmax
  EXPECT_EQ(ErrorOf(short_file),
            "bad.TextGrid:14: expected a number (the xmax of tier 'phones', interval 1), found "
            "\"x\"");
  EXPECT_EQ(ErrorOf("File type = \"ooTextFile\"\nObject class = \"Pitch\"\n"),
            "bad.TextGrid:2: expected \"TextGrid\" (the object class), found \"Pitch\"");
  std::string truncated = kShortFormat;
  truncated.resize(truncated.find("\"release\""));  // the end is on line 31
  EXPECT_EQ(ErrorOf(truncated),
            "bad.TextGrid:31: expected a string (the label of tier 'bursts', point 1), found "
            "the end of the file");
}

// Found by tests/fuzz/textgrid: a count no file can hold was cast to an integer (undefined
// behaviour), and a Latin-1 label reached the evaluation's JSON, which refused it with an
// internal error. Both are now input errors naming the line.
TEST(TextGrid, RefusesAnImpossibleCountAndALabelThatIsNotUtf8) {
  EXPECT_EQ(ErrorOf("File type = \"ooTextFile\"\n\"TextGrid\"\n0\n1\n<exists>\n1e300\n"),
            "bad.TextGrid:6: expected a count, a whole number from 0 to 2147483647 (the number "
            "of tiers), found '1e300'");
  std::string latin1 = kShortFormat;
  latin1.replace(latin1.find("\"a\""), 3, "\"\xE9\"");  // the label of interval 2, line 18
  EXPECT_EQ(ErrorOf(latin1),
            "bad.TextGrid:18: a string that is not UTF-8 text (save the TextGrid as UTF-8 or "
            "UTF-16)");
}

TEST(TextGrid, ReadErrorNamesTheMissingFile) {
  testing::TempDir dir;
  try {
    ReadTextGrid(dir / "missing.TextGrid");
    FAIL() << "no error";
  } catch (const core::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("missing.TextGrid"), std::string::npos);
  }
}

}  // namespace
}  // namespace plavis::corpora
