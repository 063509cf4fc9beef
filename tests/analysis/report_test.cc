#include "analysis/report.h"

#include <gtest/gtest.h>

namespace plavis::analysis {
namespace {

TEST(TopLevelSvgs, KeepsNestedSvgInsideItsFigureAndSkipsLookalikes) {
  // Two figures; the first holds a nested clipping <svg>; "<svgfoo" is not an svg element.
  const std::string page =
      "<p>a</p><svg xmlns=\"x\" width=\"2\"><svg x=\"1\"><rect/></svg><text>t</text></svg>"
      "<svgfoo/><div><svg><circle/></svg></div>";
  const auto f = TopLevelSvgs(page);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0], "<svg xmlns=\"x\" width=\"2\"><svg x=\"1\"><rect/></svg><text>t</text></svg>\n");
  EXPECT_EQ(f[1], "<svg><circle/></svg>\n");
}

TEST(TopLevelSvgs, AnUnclosedFigureIsDropped) {
  EXPECT_TRUE(TopLevelSvgs("<svg><rect/>").empty());
  EXPECT_TRUE(TopLevelSvgs("no figure").empty());
}

}  // namespace
}  // namespace plavis::analysis
