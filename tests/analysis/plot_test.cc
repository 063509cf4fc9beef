#include "analysis/plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"

namespace plavis::analysis::plot {
namespace {

// Coordinates are written with 2 decimals.
constexpr double kPx = 0.006;

using Attributes = std::map<std::string, std::string>;

/// One parsed element: its attributes and, for <text>, its content.
struct Element {
  Attributes attributes;
  std::string text;
  double Num(const std::string& name) const { return std::atof(attributes.at(name).c_str()); }
  bool Has(const std::string& name) const { return attributes.count(name) > 0; }
};

/// Every <tag ...> of `svg`, in document order (attribute values contain no '>', being escaped).
std::vector<Element> Elements(const std::string& svg, const std::string& tag) {
  std::vector<Element> found;
  const std::string open = "<" + tag + " ";
  for (std::size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, at + 1)) {
    const std::size_t end = svg.find('>', at);
    Element e;
    std::size_t i = at + open.size();
    while (true) {
      const std::size_t eq = svg.find("=\"", i);
      if (eq == std::string::npos || eq > end) break;
      const std::size_t close = svg.find('"', eq + 2);
      std::size_t name_start = svg.find_last_of(' ', eq) + 1;
      e.attributes[svg.substr(name_start, eq - name_start)] = svg.substr(eq + 2, close - eq - 2);
      i = close + 1;
    }
    if (svg[end - 1] != '/') {
      const std::size_t content_end = svg.find('<', end);
      e.text = svg.substr(end + 1, content_end - end - 1);
    }
    found.push_back(e);
  }
  return found;
}

std::vector<Element> WithClass(const std::vector<Element>& elements, const std::string& cls) {
  std::vector<Element> out;
  for (const auto& e : elements) {
    if (e.Has("class") && e.attributes.at("class") == cls) out.push_back(e);
  }
  return out;
}

const Element* TextWithContent(const std::vector<Element>& texts, const std::string& content) {
  for (const auto& t : texts) {
    if (t.text == content) return &t;
  }
  return nullptr;
}

/// Minimal XML well-formedness: one <svg> root with the SVG namespace, size and viewBox; tags
/// balanced and properly nested; attribute values quoted; '&' only in entity references.
::testing::AssertionResult WellFormed(const std::string& svg) {
  if (svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) != 0) {
    return ::testing::AssertionFailure() << "does not start with a namespaced <svg>";
  }
  const Element root = Elements(svg, "svg").front();
  if (!root.Has("width") || !root.Has("height") || !root.Has("viewBox")) {
    return ::testing::AssertionFailure() << "root lacks width, height or viewBox";
  }
  std::vector<std::string> open;
  bool closed_root = false;
  for (std::size_t i = 0; i < svg.size(); ++i) {
    const char c = svg[i];
    if (c == '&') {
      static const char* kEntities[] = {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"};
      bool ok = false;
      for (const char* entity : kEntities)
        ok = ok || svg.compare(i, std::strlen(entity), entity) == 0;
      if (!ok) return ::testing::AssertionFailure() << "bare & at " << i;
      continue;
    }
    if (c == '>') return ::testing::AssertionFailure() << "stray > at " << i;
    if (c != '<') continue;
    if (closed_root) return ::testing::AssertionFailure() << "content after the root at " << i;
    const std::size_t end = svg.find('>', i);
    if (end == std::string::npos) return ::testing::AssertionFailure() << "unclosed tag at " << i;
    std::string tag = svg.substr(i + 1, end - i - 1);
    if (tag.find('<') != std::string::npos) {
      return ::testing::AssertionFailure() << "< inside a tag at " << i;
    }
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) {
      return ::testing::AssertionFailure() << "unbalanced quotes in <" << tag << ">";
    }
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || open.back() != name) {
        return ::testing::AssertionFailure()
               << "</" << name << "> closes " << (open.empty() ? "nothing" : open.back());
      }
      open.pop_back();
      closed_root = open.empty();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = end;
  }
  if (!open.empty()) return ::testing::AssertionFailure() << "<" << open.back() << "> not closed";
  if (!closed_root) return ::testing::AssertionFailure() << "no root element";
  return ::testing::AssertionSuccess();
}

/// Width 520 × height 340, one series (no legend), y fixed to [0, 100], x ticks 0 and 10.
/// Plot area (plot.h): x 64..504, y 40..292. Padded ranges: x [-0.4, 10.4] (span 10.8),
/// y [-4, 104] (span 108). So X(x) = 64 + (x + 0.4) / 10.8 × 440, Y(y) = 292 − (y + 4) / 108 × 252.
LinePlot SimpleLinePlot() {
  LinePlot plot;
  plot.title = "Identification";
  plot.x_label = "SNR (dB)";
  plot.y_label = "identification rate (%)";
  plot.y_min = 0;
  plot.y_max = 100;
  plot.x_ticks = {0, 10};
  Series s;
  s.name = "audio";
  s.x = {0, 5, 10};
  s.y = {0, 50, 100};
  plot.series = {s};
  return plot;
}

TEST(LinePlot, PlacesMarkersAtTheDocumentedPixels) {
  const std::string svg = RenderLinePlot(SimpleLinePlot());
  ASSERT_TRUE(WellFormed(svg));
  const auto markers = WithClass(Elements(svg, "circle"), "marker");
  ASSERT_EQ(markers.size(), 3u);
  // X(0) = 64 + 0.4/10.8·440 = 80.296, Y(0) = 292 − 4/108·252 = 282.667.
  EXPECT_NEAR(markers[0].Num("cx"), 80.296, kPx);
  EXPECT_NEAR(markers[0].Num("cy"), 282.667, kPx);
  // X(5) = 64 + 5.4/10.8·440 = 284, Y(50) = 292 − 54/108·252 = 166.
  EXPECT_NEAR(markers[1].Num("cx"), 284, kPx);
  EXPECT_NEAR(markers[1].Num("cy"), 166, kPx);
  // X(10) = 64 + 10.4/10.8·440 = 487.704, Y(100) = 292 − 104/108·252 = 49.333.
  EXPECT_NEAR(markers[2].Num("cx"), 487.704, kPx);
  EXPECT_NEAR(markers[2].Num("cy"), 49.333, kPx);
}

TEST(LinePlot, DrawsNiceYTicksAndTheGivenXTicks) {
  const std::string svg = RenderLinePlot(SimpleLinePlot());
  const auto texts = Elements(svg, "text");
  // y ticks 0, 20, ..., 100; "20" right-aligned 8 px left of the axis, at Y(20) = 236.
  for (const char* label : {"0", "20", "40", "60", "80", "100"}) {
    EXPECT_NE(TextWithContent(texts, label), nullptr) << label;
  }
  const Element* twenty = TextWithContent(texts, "20");
  ASSERT_NE(twenty, nullptr);
  EXPECT_NEAR(twenty->Num("x"), 56, kPx);
  EXPECT_NEAR(twenty->Num("y"), 236 + 0.35 * 12, kPx);
  EXPECT_EQ(twenty->attributes.at("text-anchor"), "end");
  // The tick mark itself: 5 px outwards from the axis at x = 64.
  EXPECT_NE(svg.find("<line x1=\"59\" y1=\"236\" x2=\"64\" y2=\"236\""), std::string::npos);
  // x tick 10 centred under X(10), 19 px below the plot area.
  const Element* ten = TextWithContent(texts, "10");
  ASSERT_NE(ten, nullptr);
  EXPECT_NEAR(ten->Num("x"), 487.704, kPx);
  EXPECT_NEAR(ten->Num("y"), 311, kPx);
  // Title and axis titles are present; the y axis title is turned.
  EXPECT_NE(TextWithContent(texts, "Identification"), nullptr);
  EXPECT_NE(TextWithContent(texts, "SNR (dB)"), nullptr);
  const Element* y_title = TextWithContent(texts, "identification rate (%)");
  ASSERT_NE(y_title, nullptr);
  EXPECT_EQ(y_title->attributes.at("transform").rfind("rotate(-90", 0), 0u);
}

TEST(LinePlot, NegativeTickLabelsUseAMinusSign) {
  LinePlot plot = SimpleLinePlot();
  plot.x_ticks = {-24, -12, 0};
  const auto texts = Elements(RenderLinePlot(plot), "text");
  EXPECT_NE(TextWithContent(texts, "\u221224"), nullptr);
  EXPECT_NE(TextWithContent(texts, "\u221212"), nullptr);
  EXPECT_EQ(TextWithContent(texts, "-24"), nullptr);
}

TEST(LinePlot, MissingPointsBreakTheLine) {
  LinePlot plot = SimpleLinePlot();
  plot.series[0].x = {0, 2.5, 5, 7.5, 10};
  plot.series[0].y = {0, 50, std::nullopt, 100, 100};
  const std::string svg = RenderLinePlot(plot);
  const auto lines = WithClass(Elements(svg, "path"), "line");
  ASSERT_EQ(lines.size(), 1u);
  const std::string d = lines[0].attributes.at("d");
  // Two pieces: (0, 0)-(2.5, 50), then (7.5, 100)-(10, 100). X(7.5) = 64 + 7.9/10.8·440.
  EXPECT_EQ(std::count(d.begin(), d.end(), 'M'), 2);
  EXPECT_EQ(std::count(d.begin(), d.end(), 'L'), 2);
  EXPECT_NE(d.find("M385.85,49.33L487.7,49.33"), std::string::npos) << d;
  EXPECT_EQ(WithClass(Elements(svg, "circle"), "marker").size(), 4u);
}

TEST(LinePlot, DrawsErrorBarsWithCaps) {
  LinePlot plot = SimpleLinePlot();
  plot.series[0].low = {std::nullopt, 40, std::nullopt};
  plot.series[0].high = {std::nullopt, 60, std::nullopt};
  const std::string svg = RenderLinePlot(plot);
  const auto bars = WithClass(Elements(svg, "line"), "error-bar");
  ASSERT_EQ(bars.size(), 1u);
  // At X(5) = 284, from Y(40) = 292 − 44/108·252 = 189.333 to Y(60) = 142.667.
  EXPECT_NEAR(bars[0].Num("x1"), 284, kPx);
  EXPECT_NEAR(bars[0].Num("y1"), 189.333, kPx);
  EXPECT_NEAR(bars[0].Num("y2"), 142.667, kPx);
  // Caps 8 px wide at both ends.
  EXPECT_NE(svg.find("<line x1=\"280\" y1=\"189.33\" x2=\"288\" y2=\"189.33\""), std::string::npos);
  EXPECT_NE(svg.find("<line x1=\"280\" y1=\"142.67\" x2=\"288\" y2=\"142.67\""), std::string::npos);
}

TEST(LinePlot, SeveralSeriesGetALegendDistinctStylesAndSideBySideBars) {
  LinePlot plot = SimpleLinePlot();
  plot.series[0].low = plot.series[0].high = {std::nullopt, std::nullopt, std::nullopt};
  plot.series[0].low[1] = 45;
  Series visual = plot.series[0];
  visual.name = "audiovisual";
  plot.series.push_back(visual);
  const std::string svg = RenderLinePlot(plot);
  ASSERT_TRUE(WellFormed(svg));
  const auto texts = Elements(svg, "text");
  EXPECT_NE(TextWithContent(texts, "audio"), nullptr);
  EXPECT_NE(TextWithContent(texts, "audiovisual"), nullptr);
  // Series 0: blue circles, series 1: vermillion (non-circle) markers, legend included.
  const auto circles = WithClass(Elements(svg, "circle"), "marker");
  const auto shapes = WithClass(Elements(svg, "path"), "marker");
  ASSERT_EQ(circles.size(), 4u);  // 3 points + legend sample
  ASSERT_EQ(shapes.size(), 4u);
  EXPECT_EQ(circles[0].attributes.at("fill"), "#0072B2");
  EXPECT_EQ(shapes[0].attributes.at("fill"), "#D55E00");
  // One legend row moves the plot area top to 60: Y(50) = 292 − 54/108·232 = 176. With error
  // bars, two series stand 4 px apart: series 0 at X(5) − 2 = 282.
  EXPECT_NEAR(circles[2].Num("cx"), 282, kPx);
  EXPECT_NEAR(circles[2].Num("cy"), 176, kPx);
}

TEST(LinePlot, RejectsSeriesOfMismatchedLengths) {
  LinePlot plot = SimpleLinePlot();
  plot.series[0].y.pop_back();
  EXPECT_THROW(RenderLinePlot(plot), core::InputError);
}

/// 2 × 3 matrix, labels a b / a b c. Geometry (34 px cells): row labels 7.2 px wide, so the
/// matrix starts at x = max(48, 40 + 7.2) = 48 and y = 40.
Heatmap SmallHeatmap() {
  Heatmap h;
  h.row_axis = "stimulus";
  h.column_axis = "response";
  h.row_labels = {"a", "b"};
  h.column_labels = {"a", "b", "c"};
  h.values.resize(2, 3);
  h.values << 5, 0, 1, 0, 0, 7;
  return h;
}

TEST(Heatmap, PrintsOneCountPerNonZeroCell) {
  const std::string svg = RenderHeatmap(SmallHeatmap());
  ASSERT_TRUE(WellFormed(svg));
  const auto counts = WithClass(Elements(svg, "text"), "count");
  ASSERT_EQ(counts.size(), 3u);
  EXPECT_EQ(counts[0].text, "5");
  EXPECT_EQ(counts[1].text, "1");
  EXPECT_EQ(counts[2].text, "7");
  // Cell (0, 2) spans x 116..150, y 40..74: its count is centred at (133, 57).
  EXPECT_NEAR(counts[1].Num("x"), 133, kPx);
  EXPECT_NEAR(counts[1].Num("y"), 57 + 0.35 * 12, kPx);
  const auto cells = WithClass(Elements(svg, "rect"), "cell");
  ASSERT_EQ(cells.size(), 6u);
  EXPECT_NEAR(cells[2].Num("x"), 116, kPx);
  EXPECT_NEAR(cells[2].Num("y"), 40, kPx);
}

TEST(Heatmap, ColoursRowNormalisedFromWhiteToDarkBlue) {
  const std::string svg = RenderHeatmap(SmallHeatmap());
  const auto cells = WithClass(Elements(svg, "rect"), "cell");
  const auto counts = WithClass(Elements(svg, "text"), "count");
  // Row maxima are 5 and 7: both are the darkest blue, with white text.
  EXPECT_EQ(cells[0].attributes.at("fill"), "#08306b");
  EXPECT_EQ(cells[5].attributes.at("fill"), "#08306b");
  EXPECT_EQ(counts[0].attributes.at("fill"), "#ffffff");
  EXPECT_EQ(cells[1].attributes.at("fill"), "#ffffff");
  // 1/5 = 0.2 → position 1.6 on the 9 stops: 0.6 of the way from #deebf7 to #c6dbef
  // (222 − 14.4, 235 − 9.6, 247 − 4.8) = (208, 225, 242) = #d0e1f2, with black text.
  EXPECT_EQ(cells[2].attributes.at("fill"), "#d0e1f2");
  EXPECT_EQ(counts[1].attributes.at("fill"), "#000000");
}

TEST(Heatmap, GlobalScaleUsesTheMatrixMaximum) {
  Heatmap h = SmallHeatmap();
  h.row_normalised = false;
  const auto cells = WithClass(Elements(RenderHeatmap(h), "rect"), "cell");
  EXPECT_EQ(cells[5].attributes.at("fill"), "#08306b");
  // 5/7 → position 5.714: 0.714 from #4292c6 (66,146,198) to #2171b5 (33,113,181)
  // = (42.43, 122.43, 185.86) = #2a7aba.
  EXPECT_EQ(cells[0].attributes.at("fill"), "#2a7aba");
}

TEST(Heatmap, OutlinesCellsWhereResponseEqualsStimulus) {
  const std::string svg = RenderHeatmap(SmallHeatmap());
  const auto diagonal = WithClass(Elements(svg, "rect"), "diagonal");
  ASSERT_EQ(diagonal.size(), 2u);  // (a, a) and (b, b); row b has no "c"
  EXPECT_NEAR(diagonal[0].Num("x"), 48 + 1, kPx);
  EXPECT_NEAR(diagonal[1].Num("x"), 82 + 1, kPx);
  EXPECT_NEAR(diagonal[1].Num("y"), 74 + 1, kPx);
  const auto texts = Elements(svg, "text");
  for (const char* label : {"a", "b", "c", "stimulus", "response"}) {
    EXPECT_NE(TextWithContent(texts, label), nullptr) << label;
  }
}

TEST(Heatmap, PrintsTheRequestedDecimals) {
  Heatmap h = SmallHeatmap();
  h.values(0, 2) = 0.25;
  h.decimals = 1;
  const auto counts = WithClass(Elements(RenderHeatmap(h), "text"), "count");
  ASSERT_EQ(counts.size(), 3u);
  EXPECT_EQ(counts[0].text, "5.0");
  EXPECT_EQ(counts[1].text, "0.2");  // printf rounds 0.25 to even
}

TEST(Heatmap, RejectsLabelsThatDoNotMatchTheMatrix) {
  Heatmap h = SmallHeatmap();
  h.column_labels.pop_back();
  EXPECT_THROW(RenderHeatmap(h), core::InputError);
}

/// Three leaves: (A, B) merge at 1, then C joins at 2; order C A B.
DendrogramPlot ThreeLeaves() {
  DendrogramPlot plot;
  plot.title = "Tree";
  plot.tree.labels = {"A", "B", "C"};
  plot.tree.merge = {{-1, -2}, {-3, 1}};
  plot.tree.height = {1, 2};
  plot.tree.order = {3, 1, 2};
  return plot;
}

TEST(Dendrogram, DrawsULinksAtTheMergeHeights) {
  // 420 × 300: y ticks 0.0 .. 2.0 (21.6 px wide) so x runs from 64 to 404 in 3 slots of
  // 113.33 px: C at 120.67, A at 234, B at 347.33. Height 0 at y = 272, 2 at y = 40:
  // y(1) = 272 − 116 = 156.
  const std::string svg = RenderDendrogram(ThreeLeaves());
  ASSERT_TRUE(WellFormed(svg));
  const auto links = WithClass(Elements(svg, "path"), "link");
  ASSERT_EQ(links.size(), 2u);
  EXPECT_EQ(links[0].attributes.at("d"), "M234 272 V156 H347.33 V272");
  // (A, B) stands at (234 + 347.33) / 2 = 290.67.
  EXPECT_EQ(links[1].attributes.at("d"), "M120.67 272 V40 H290.67 V156");
  const auto texts = Elements(svg, "text");
  const Element* c = TextWithContent(texts, "C");
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->Num("x"), 120.667, kPx);
  EXPECT_NEAR(c->Num("y"), 290, kPx);
  for (const char* tick : {"0.0", "0.5", "1.0", "1.5", "2.0", "dissimilarity"}) {
    EXPECT_NE(TextWithContent(texts, tick), nullptr) << tick;
  }
}

TEST(Dendrogram, DrawsTheCutAndCountsItsClasses) {
  DendrogramPlot plot = ThreeLeaves();
  plot.cut_height = 1.5;
  const std::string svg = RenderDendrogram(plot);
  ASSERT_TRUE(WellFormed(svg));
  const auto cut = WithClass(Elements(svg, "line"), "cut");
  ASSERT_EQ(cut.size(), 1u);
  // y(1.5) = 272 − 1.5/2·232 = 98; the line ends where the labels begin: 404 − 6 − 9·7.2.
  EXPECT_NEAR(cut[0].Num("y1"), 98, kPx);
  EXPECT_NEAR(cut[0].Num("x1"), 64, kPx);
  EXPECT_NEAR(cut[0].Num("x2"), 333.2, kPx);
  EXPECT_TRUE(cut[0].Has("stroke-dasharray"));
  const auto texts = Elements(svg, "text");
  EXPECT_NE(TextWithContent(texts, "h = 1.5"), nullptr);
  EXPECT_NE(TextWithContent(texts, "2 classes"), nullptr);  // {A, B} and {C}
  const auto links = WithClass(Elements(svg, "path"), "link");
  EXPECT_EQ(links[0].attributes.at("stroke"), "#0072B2");  // below the cut: class colour
  EXPECT_EQ(links[1].attributes.at("stroke"), "#000000");  // above it
}

TEST(Dendrogram, RejectsATreeThatIsNotHclustShaped) {
  DendrogramPlot plot = ThreeLeaves();
  plot.tree.order = {1, 1, 2};
  EXPECT_THROW(RenderDendrogram(plot), core::InputError);
  plot = ThreeLeaves();
  plot.tree.merge[1] = {-3, 2};  // refers to its own row
  EXPECT_THROW(RenderDendrogram(plot), core::InputError);
  plot = ThreeLeaves();
  plot.tree.height.pop_back();
  EXPECT_THROW(RenderDendrogram(plot), core::InputError);
}

/// 560 × 320, 4 categories, one series, y fixed to [0, 1]: plot area x 64..544 (bands of 120),
/// y 40..272; y padded to [-0.04, 1.04], so Y(v) = 272 − (v + 0.04)/1.08 × 232.
DotPlot SmallDotPlot() {
  DotPlot plot;
  plot.title = "Gain";
  plot.x_label = "participant";
  plot.y_label = "R_vc";
  plot.categories = {"P01", "P02", "P03", "P04"};
  plot.series_names = {"natural"};
  plot.values = {{0.0, 0.5, std::nullopt, 1.0}};
  plot.y_min = 0;
  plot.y_max = 1;
  plot.reference = 0.5;
  return plot;
}

TEST(DotPlot, PlacesDotsInTheCategoryBands) {
  const std::string svg = RenderDotPlot(SmallDotPlot());
  ASSERT_TRUE(WellFormed(svg));
  const auto dots = WithClass(Elements(svg, "circle"), "marker");
  ASSERT_EQ(dots.size(), 3u);  // the missing value is not drawn
  EXPECT_NEAR(dots[0].Num("cx"), 124, kPx);
  EXPECT_NEAR(dots[0].Num("cy"), 263.407, kPx);
  EXPECT_NEAR(dots[1].Num("cx"), 244, kPx);
  EXPECT_NEAR(dots[1].Num("cy"), 156, kPx);
  EXPECT_NEAR(dots[2].Num("cx"), 484, kPx);
  EXPECT_NEAR(dots[2].Num("cy"), 48.593, kPx);
  const auto reference = WithClass(Elements(svg, "line"), "reference");
  ASSERT_EQ(reference.size(), 1u);
  EXPECT_NEAR(reference[0].Num("y1"), 156, kPx);
  EXPECT_TRUE(reference[0].Has("stroke-dasharray"));
  const auto texts = Elements(svg, "text");
  for (const char* label : {"P01", "P04", "participant", "R_vc", "0.0", "1.0"}) {
    EXPECT_NE(TextWithContent(texts, label), nullptr) << label;
  }
}

TEST(DotPlot, TwoSeriesGetALegendAndDistinctMarkers) {
  DotPlot plot = SmallDotPlot();
  plot.series_names = {"natural", "plf"};
  plot.values.push_back({0.25, 0.25, 0.25, 0.25});
  const std::string svg = RenderDotPlot(plot);
  ASSERT_TRUE(WellFormed(svg));
  const auto circles = WithClass(Elements(svg, "circle"), "marker");
  const auto squares = WithClass(Elements(svg, "path"), "marker");
  EXPECT_EQ(circles.size(), 4u);  // 3 dots + legend
  EXPECT_EQ(squares.size(), 5u);  // 4 dots + legend
  EXPECT_NE(TextWithContent(Elements(svg, "text"), "plf"), nullptr);
  // Side by side, 4 px apart: the first series 2 px left of the band centre.
  EXPECT_NEAR(circles[1].Num("cx"), 122, kPx);
}

TEST(DotPlot, TurnsLabelsThatDoNotFitTheirBand) {
  DotPlot plot = SmallDotPlot();
  plot.width = 140;  // bands of (124 − 64) / 4 = 15 px, narrower than "P01"
  const auto texts = Elements(RenderDotPlot(plot), "text");
  const Element* label = TextWithContent(texts, "P01");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->attributes.at("transform").rfind("rotate(-45", 0), 0u);
}

TEST(DotPlot, RejectsValuesNotMatchingTheCategories) {
  DotPlot plot = SmallDotPlot();
  plot.values[0].pop_back();
  EXPECT_THROW(RenderDotPlot(plot), core::InputError);
}

TEST(Escape, ReplacesTheFourMarkupCharacters) {
  EXPECT_EQ(Escape("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
  EXPECT_EQ(Escape("x > 1"), "x &gt; 1");
  EXPECT_EQ(Escape(std::string("bell\x07") + "\ttab"), "bell\ttab");
  EXPECT_EQ(Escape("\u2212 caf\u00e9"), "\u2212 caf\u00e9");
}

TEST(Escape, KeepsEveryFigureWellFormedWithHostileLabels) {
  const std::string nasty = "<b>&\"x\"";
  LinePlot line = SimpleLinePlot();
  line.title = line.x_label = line.y_label = line.series[0].name = nasty;
  line.series.push_back(line.series[0]);
  EXPECT_TRUE(WellFormed(RenderLinePlot(line)));
  Heatmap heatmap = SmallHeatmap();
  heatmap.title = heatmap.row_axis = heatmap.column_axis = heatmap.row_labels[0] = nasty;
  EXPECT_TRUE(WellFormed(RenderHeatmap(heatmap)));
  DendrogramPlot tree = ThreeLeaves();
  tree.title = tree.y_label = tree.tree.labels[0] = nasty;
  EXPECT_TRUE(WellFormed(RenderDendrogram(tree)));
  DotPlot dots = SmallDotPlot();
  dots.title = dots.categories[0] = dots.series_names[0] = nasty;
  EXPECT_TRUE(WellFormed(RenderDotPlot(dots)));
  EXPECT_NE(RenderDotPlot(dots).find("&lt;b&gt;&amp;&quot;x&quot;"), std::string::npos);
}

/// 560 × 320, y fixed to [0, 40] (ticks 0, 10, .., 40, 14.4 px wide: left stays 64); plot area
/// x 64..544 (two bands of 240, centres 184 and 424), y 40..272; y padded to [−1.6, 41.6]:
/// Y(v) = 272 − (v + 1.6) / 43.2 × 232. Boxes are min(120, 48) = 48 px wide.
BoxPlot SmallBoxPlot() {
  BoxPlot plot;
  plot.title = "Modelling error";
  plot.x_label = "data";
  plot.y_label = "RMS error (mm)";
  plot.categories = {"training", "residual"};
  plot.values = {{1, 2, 3, 4, 7, 10, 30}, {1, 2, 3, 4, 7, 10}};
  plot.y_min = 0;
  plot.y_max = 40;
  return plot;
}

TEST(BoxPlot, PlacesBoxesMediansWhiskersAndOutliers) {
  const std::string svg = RenderBoxPlot(SmallBoxPlot());
  ASSERT_TRUE(WellFormed(svg));
  const auto boxes = WithClass(Elements(svg, "rect"), "box");
  ASSERT_EQ(boxes.size(), 2u);
  // Box 1: x 184 − 24 = 160, from Y(8.5) = 272 − 10.1/43.2·232 = 217.759 down to
  // Y(2.5) = 249.981 (height 6/43.2·232 = 32.222).
  EXPECT_NEAR(boxes[0].Num("x"), 160, kPx);
  EXPECT_NEAR(boxes[0].Num("width"), 48, kPx);
  EXPECT_NEAR(boxes[0].Num("y"), 217.759, kPx);
  EXPECT_NEAR(boxes[0].Num("height"), 32.222, kPx);
  // Box 2 (type-7 quartiles 2.25, 6.25): x 400, Y(6.25) = 229.843, height 4/43.2·232 = 21.481.
  EXPECT_NEAR(boxes[1].Num("x"), 400, kPx);
  EXPECT_NEAR(boxes[1].Num("y"), 229.843, kPx);
  EXPECT_NEAR(boxes[1].Num("height"), 21.481, kPx);
  const auto medians = WithClass(Elements(svg, "line"), "median");
  ASSERT_EQ(medians.size(), 2u);
  EXPECT_NEAR(medians[0].Num("y1"), 241.926, kPx);  // Y(4)
  EXPECT_NEAR(medians[0].Num("x1"), 160, kPx);
  EXPECT_NEAR(medians[0].Num("x2"), 208, kPx);
  EXPECT_NEAR(medians[1].Num("y1"), 272 - 5.1 / 43.2 * 232, kPx);  // Y(3.5)
  const auto whiskers = WithClass(Elements(svg, "line"), "whisker");
  ASSERT_EQ(whiskers.size(), 4u);
  // Upper whisker of box 1 from Q3 to 10: Y(10) = 209.704; lower one to Y(1) = 258.037.
  EXPECT_NEAR(whiskers[0].Num("x1"), 184, kPx);
  EXPECT_NEAR(whiskers[0].Num("y1"), 217.759, kPx);
  EXPECT_NEAR(whiskers[0].Num("y2"), 209.704, kPx);
  EXPECT_NEAR(whiskers[1].Num("y2"), 258.037, kPx);
  const auto outliers = WithClass(Elements(svg, "circle"), "outlier");
  ASSERT_EQ(outliers.size(), 1u);
  EXPECT_NEAR(outliers[0].Num("cx"), 184, kPx);
  EXPECT_NEAR(outliers[0].Num("cy"), 102.296, kPx);  // Y(30)
  EXPECT_EQ(outliers[0].attributes.at("fill"), "none");
  EXPECT_NE(svg.find("<title>training: n = 7, Q1 2.5, median 4, Q3 8.5, whiskers 1 to 10, 1 "
                     "outlier</title>"),
            std::string::npos);
  const auto texts = Elements(svg, "text");
  for (const char* label : {"training", "residual", "RMS error (mm)", "0", "40"}) {
    EXPECT_NE(TextWithContent(texts, label), nullptr) << label;
  }
}

TEST(BoxPlot, SkipsEmptyCategoriesAndRejectsMismatchedValues) {
  BoxPlot plot = SmallBoxPlot();
  plot.values[1] = {std::nan("")};
  const std::string svg = RenderBoxPlot(plot);
  ASSERT_TRUE(WellFormed(svg));
  EXPECT_EQ(WithClass(Elements(svg, "rect"), "box").size(), 1u);
  EXPECT_NE(TextWithContent(Elements(svg, "text"), "residual"), nullptr);
  plot.values.pop_back();
  EXPECT_THROW(RenderBoxPlot(plot), core::InputError);
}

/// 460 × 420, x and y fixed to [−2, 2] (ticks −2 .. 2, "−2" 14.4 px wide: left 64); plot area
/// x 64..444, y 40..372; padded to [−2.16, 2.16]: X(v) = 64 + (v + 2.16) / 4.32 × 380,
/// Y(v) = 372 − (v + 2.16) / 4.32 × 332.
ScatterPlot SmallScatter() {
  ScatterPlot plot;
  plot.title = "Factorial plane";
  plot.x_label = "jaw1";
  plot.y_label = "lips1";
  plot.x = {0, 1, -2, std::nan("")};
  plot.y = {0, -1, 2, 1};
  plot.labels = {"a", "i", "u", "nan"};
  plot.zero_lines = true;
  plot.x_min = plot.y_min = -2;
  plot.x_max = plot.y_max = 2;
  return plot;
}

TEST(ScatterPlot, PlacesPointsLabelsAndZeroLines) {
  const std::string svg = RenderScatterPlot(SmallScatter());
  ASSERT_TRUE(WellFormed(svg));
  const auto markers = WithClass(Elements(svg, "circle"), "marker");
  ASSERT_EQ(markers.size(), 3u);                // the NaN point is skipped
  EXPECT_NEAR(markers[0].Num("cx"), 254, kPx);  // X(0) = 64 + 190
  EXPECT_NEAR(markers[0].Num("cy"), 206, kPx);  // Y(0) = 372 − 166
  // (1, −1): X = 64 + 3.16/4.32·380 = 341.963, Y = 372 − 1.16/4.32·332 = 282.852.
  EXPECT_NEAR(markers[1].Num("cx"), 341.963, kPx);
  EXPECT_NEAR(markers[1].Num("cy"), 282.852, kPx);
  EXPECT_EQ(markers[1].attributes.at("fill"), "#0072B2");
  const auto labels = WithClass(Elements(svg, "text"), "point-label");
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_EQ(labels[1].text, "i");
  EXPECT_NEAR(labels[1].Num("x"), 346.963, kPx);
  EXPECT_NEAR(labels[1].Num("y"), 278.852, kPx);
  const auto zero = WithClass(Elements(svg, "line"), "zero");
  ASSERT_EQ(zero.size(), 2u);
  EXPECT_NEAR(zero[0].Num("x1"), 254, kPx);
  EXPECT_NEAR(zero[1].Num("y1"), 206, kPx);
  EXPECT_TRUE(zero[0].Has("stroke-dasharray"));
  const auto texts = Elements(svg, "text");
  for (const char* label : {"jaw1", "lips1", "\u22122", "0", "2", "Factorial plane"}) {
    EXPECT_NE(TextWithContent(texts, label), nullptr) << label;
  }
}

TEST(ScatterPlot, GroupsGetColoursMarkersAndALegend) {
  ScatterPlot plot = SmallScatter();
  plot.groups = {"V = a", "V = i", "V = a", "V = u"};
  const std::string svg = RenderScatterPlot(plot);
  ASSERT_TRUE(WellFormed(svg));
  const auto circles = WithClass(Elements(svg, "circle"), "marker");
  const auto shapes = WithClass(Elements(svg, "path"), "marker");
  EXPECT_EQ(circles.size(), 3u);  // 2 points of "V = a" + its legend sample
  EXPECT_EQ(shapes.size(), 3u);   // 1 point of "V = i" + legend samples of "V = i" and "V = u"
  EXPECT_EQ(shapes[0].attributes.at("fill"), "#D55E00");
  EXPECT_NE(TextWithContent(Elements(svg, "text"), "V = u"), nullptr);
  // One legend row moves the top to 60: Y(0) = 372 − 2.16/4.32·312 = 216.
  EXPECT_NEAR(circles[1].Num("cy"), 216, kPx);
}

TEST(ScatterPlot, RejectsMismatchedLengths) {
  ScatterPlot plot = SmallScatter();
  plot.y.pop_back();
  EXPECT_THROW(RenderScatterPlot(plot), core::InputError);
  plot = SmallScatter();
  plot.labels.pop_back();
  EXPECT_THROW(RenderScatterPlot(plot), core::InputError);
  plot = SmallScatter();
  plot.groups = {"a"};
  EXPECT_THROW(RenderScatterPlot(plot), core::InputError);
}

TEST(Escape, KeepsBoxAndScatterPlotsWellFormedWithHostileLabels) {
  const std::string nasty = "<b>&\"x\"";
  BoxPlot box = SmallBoxPlot();
  box.title = box.x_label = box.y_label = box.categories[0] = nasty;
  EXPECT_TRUE(WellFormed(RenderBoxPlot(box)));
  ScatterPlot scatter = SmallScatter();
  scatter.title = scatter.labels[0] = nasty;
  scatter.groups = {nasty, "b", "b", "b"};
  EXPECT_TRUE(WellFormed(RenderScatterPlot(scatter)));
}

}  // namespace
}  // namespace plavis::analysis::plot
