// RenderBoxPlot (plot.h): one Tukey box per category (ComputeBoxStats, order_statistics.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/plot.h"
#include "analysis/plot_axes.h"
#include "core/error.h"
#include "core/text.h"

#include "analysis/order_statistics.h"

namespace plavis::analysis::plot {
namespace {

constexpr const char* kBoxFill = "#dcebf7";
constexpr double kMaxBoxWidth = 48;
constexpr double kOutlierRadius = 3;

/// "n = 7, Q1 2.5, median 4, Q3 8.5, whiskers 1 to 10, 1 outlier": the hover text of a box.
std::string BoxSummary(const std::string& category, const BoxStats& b) {
  std::string out = category + ": n = " + std::to_string(b.n) + ", Q1 " + CompactLabel(b.q1) +
                    ", median " + CompactLabel(b.median) + ", Q3 " + CompactLabel(b.q3) +
                    ", whiskers " + CompactLabel(b.whisker_low) + " to " +
                    CompactLabel(b.whisker_high);
  if (!b.outliers.empty()) {
    out += ", " + std::to_string(b.outliers.size()) +
           (b.outliers.size() == 1 ? " outlier" : " outliers");
  }
  return out;
}

/// Each category's box numbers (none without a finite value), and the range they span.
struct Boxes {
  std::vector<std::optional<BoxStats>> stats;
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
};

Boxes ComputeBoxes(const BoxPlot& plot) {
  const std::size_t n = plot.categories.size();
  if (plot.values.size() != n) {
    throw core::InputError(core::Format("box plot '%s': %zu samples for %zu categories",
                                        plot.title.c_str(), plot.values.size(), n));
  }
  Boxes boxes;
  boxes.stats.resize(n);
  double& y_lo = boxes.y_lo;
  double& y_hi = boxes.y_hi;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& v = plot.values[k];
    if (std::none_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) continue;
    boxes.stats[k] = ComputeBoxStats(v);
    const BoxStats& b = *boxes.stats[k];
    y_lo = std::min({y_lo, b.whisker_low, b.outliers.empty() ? b.whisker_low : b.outliers.front()});
    y_hi =
        std::max({y_hi, b.whisker_high, b.outliers.empty() ? b.whisker_high : b.outliers.back()});
  }
  return boxes;
}

/// The box of one category centred at cx: whiskers with caps, the box and its hover title, the
/// median, the outliers.
void DrawBox(Svg& svg, const Frame& f, const std::string& category, const BoxStats& b, double cx,
             double box_width) {
  const char* colour = Colour(0);
  const double half = box_width / 2, cap = box_width / 4;
  // Whiskers first, so that the box covers their ends.
  for (const auto& [from, to] : {std::pair{b.q3, b.whisker_high}, std::pair{b.q1, b.whisker_low}}) {
    svg.Line(cx, f.Y(from), cx, f.Y(to), colour, 1.2, " class=\"whisker\"");
    svg.Line(cx - cap, f.Y(to), cx + cap, f.Y(to), colour, 1.2);
  }
  svg.Raw("<rect class=\"box\" x=\"" + SvgNumber(cx - half) + "\" y=\"" + SvgNumber(f.Y(b.q3)) +
          "\" width=\"" + SvgNumber(box_width) + "\" height=\"" + SvgNumber(f.Y(b.q1) - f.Y(b.q3)) +
          "\" fill=\"" + kBoxFill + "\" stroke=\"" + colour + "\" stroke-width=\"1.2\"><title>" +
          Escape(BoxSummary(category, b)) + "</title></rect>\n");
  svg.Line(cx - half, f.Y(b.median), cx + half, f.Y(b.median), "#000000", 2, " class=\"median\"");
  for (double v : b.outliers) {
    svg.Raw("<circle class=\"outlier\" cx=\"" + SvgNumber(cx) + "\" cy=\"" + SvgNumber(f.Y(v)) +
            "\" r=\"" + SvgNumber(kOutlierRadius) + "\" fill=\"none\" stroke=\"" + colour +
            "\" stroke-width=\"1.2\"/>\n");
  }
}

}  // namespace

std::string RenderBoxPlot(const BoxPlot& plot) {
  const std::size_t n = plot.categories.size();
  const Boxes boxes = ComputeBoxes(plot);
  const YScale y = MakeYScale(boxes.y_lo, boxes.y_hi, plot.y_min, plot.y_max);
  const double width = plot.width, height = plot.height;

  const auto [f, band, rotated] = CategoryFrame(plot.categories, y, width, height, kTop);

  Svg svg(width, height, plot.title);
  svg.Title(width / 2, plot.title, width - 16);
  DrawGrid(svg, f, y.ticks);
  svg.Raw(f.Clip());
  const double box_width = std::min(0.5 * band, kMaxBoxWidth);
  for (std::size_t k = 0; k < n; ++k) {
    if (!boxes.stats[k]) continue;
    DrawBox(svg, f, plot.categories[k], *boxes.stats[k], f.X(static_cast<double>(k)), box_width);
  }
  svg.Raw("</svg>\n");

  DrawYAxis(svg, f, y.ticks, plot.y_label);
  DrawXAxis(svg, f, CategoryPositions(f, n), plot.categories, rotated, plot.x_label);
  return svg.Finish();
}

}  // namespace plavis::analysis::plot
