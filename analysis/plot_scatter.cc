// RenderScatterPlot (plot.h): labelled, grouped points in a numeric plane.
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

namespace plavis::analysis::plot {
namespace {

constexpr double kPointLabelSize = 10;

}  // namespace

std::string RenderScatterPlot(const ScatterPlot& plot) {
  const std::size_t n = plot.x.size();
  if (plot.y.size() != n || (!plot.labels.empty() && plot.labels.size() != n) ||
      (!plot.groups.empty() && plot.groups.size() != n)) {
    throw core::InputError(core::Format(
        "scatter plot '%s': %zu x, %zu y, %zu labels and %zu groups (labels and groups may be "
        "empty)",
        plot.title.c_str(), n, plot.y.size(), plot.labels.size(), plot.groups.size()));
  }
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  std::vector<std::string> group_names;
  std::vector<std::size_t> group_of(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!plot.groups.empty()) {
      const auto it = std::find(group_names.begin(), group_names.end(), plot.groups[i]);
      group_of[i] = static_cast<std::size_t>(it - group_names.begin());
      if (it == group_names.end()) group_names.push_back(plot.groups[i]);
    }
    if (!std::isfinite(plot.x[i]) || !std::isfinite(plot.y[i])) continue;
    x_lo = std::min(x_lo, plot.x[i]), x_hi = std::max(x_hi, plot.x[i]);
    y_lo = std::min(y_lo, plot.y[i]), y_hi = std::max(y_hi, plot.y[i]);
  }
  const YScale xs = MakeYScale(x_lo, x_hi, plot.x_min, plot.x_max);
  const YScale ys = MakeYScale(y_lo, y_hi, plot.y_min, plot.y_max);
  const double width = plot.width, height = plot.height;
  const Legend legend = LayoutLegend(group_names, false, width - 2 * kRight);

  Frame f;
  f.left = LeftFor(TickLabels(ys.ticks));
  f.right = width - kRight;
  f.top = TopFor(legend);
  f.bottom = height - kBottom;
  f.x_lo = xs.lo - Pad(xs.lo, xs.hi);
  f.x_hi = xs.hi + Pad(xs.lo, xs.hi);
  f.y_lo = ys.lo - Pad(ys.lo, ys.hi);
  f.y_hi = ys.hi + Pad(ys.lo, ys.hi);

  Svg svg(width, height, plot.title);
  svg.Title(width / 2, plot.title, width - 16);
  DrawLegend(svg, legend, group_names, (f.left + f.right) / 2, false);
  DrawGrid(svg, f, ys.ticks);
  for (double v : xs.ticks.values) svg.Line(f.X(v), f.top, f.X(v), f.bottom, "#e6e6e6", 1);

  svg.Raw(f.Clip());
  if (plot.zero_lines) {
    const char* dash = " stroke-dasharray=\"4 3\" class=\"zero\"";
    if (f.x_lo <= 0 && 0 <= f.x_hi) svg.Line(f.X(0), f.top, f.X(0), f.bottom, "#444444", 1, dash);
    if (f.y_lo <= 0 && 0 <= f.y_hi) svg.Line(f.left, f.Y(0), f.right, f.Y(0), "#444444", 1, dash);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(plot.x[i]) || !std::isfinite(plot.y[i])) continue;
    svg.Marker(f.X(plot.x[i]), f.Y(plot.y[i]), static_cast<int>(group_of[i]), Colour(group_of[i]));
  }
  svg.Raw("</svg>\n");
  // Labels outside the clip, so that those of points near the edge stay whole.
  for (std::size_t i = 0; i < plot.labels.size(); ++i) {
    if (!std::isfinite(plot.x[i]) || !std::isfinite(plot.y[i]) || plot.labels[i].empty()) continue;
    svg.Text(f.X(plot.x[i]) + 5, f.Y(plot.y[i]) - 4, plot.labels[i], kPointLabelSize, "start",
             " class=\"point-label\" fill=\"#333333\"");
  }

  DrawYAxis(svg, f, ys.ticks, plot.y_label);
  std::vector<double> positions;
  for (double v : xs.ticks.values) positions.push_back(f.X(v));
  DrawXAxis(svg, f, positions, ThinLabels(positions, TickLabels(xs.ticks)), false, plot.x_label);
  return svg.Finish();
}

}  // namespace plavis::analysis::plot
