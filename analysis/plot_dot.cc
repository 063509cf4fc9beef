// RenderDotPlot (plot.h): values per category and series, as dots.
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

std::string RenderDotPlot(const DotPlot& plot) {
  const std::size_t n = plot.categories.size(), series = plot.series_names.size();
  if (plot.values.size() != series) {
    throw core::InputError(core::Format("dot plot '%s': %zu series names for %zu series",
                                        plot.title.c_str(), series, plot.values.size()));
  }
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
  for (std::size_t s = 0; s < series; ++s) {
    if (plot.values[s].size() != n) {
      throw core::InputError(
          core::Format("dot plot '%s': series '%s' has %zu values for %zu "
                       "categories",
                       plot.title.c_str(), plot.series_names[s].c_str(), plot.values[s].size(), n));
    }
    for (const auto& v : plot.values[s]) {
      if (Usable(v)) y_lo = std::min(y_lo, *v), y_hi = std::max(y_hi, *v);
    }
  }
  if (plot.reference)
    y_lo = std::min(y_lo, *plot.reference), y_hi = std::max(y_hi, *plot.reference);

  const YScale y = MakeYScale(y_lo, y_hi, plot.y_min, plot.y_max);
  const double width = plot.width, height = plot.height;
  const Legend legend = LayoutLegend(plot.series_names, false, width - 2 * kRight);

  const auto [f, band, rotated] = CategoryFrame(plot.categories, y, width, height, TopFor(legend));

  Svg svg(width, height, plot.title);
  svg.Title(width / 2, plot.title, width - 16);
  DrawLegend(svg, legend, plot.series_names, (f.left + f.right) / 2, false);
  DrawGrid(svg, f, y.ticks);

  svg.Raw(f.Clip());
  if (plot.reference) {
    const double ry = f.Y(*plot.reference);
    svg.Line(f.left, ry, f.right, ry, "#444444", 1.2,
             " stroke-dasharray=\"6 4\" class=\"reference\"");
  }
  // Series side by side within a category so that equal values stay visible.
  const double dodge = series > 1 ? std::min(kDodge, 0.4 * band / static_cast<double>(series)) : 0;
  for (std::size_t s = 0; s < series; ++s) {
    const double offset = DodgeOffset(s, series, dodge);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& v = plot.values[s][k];
      if (!Usable(v)) continue;
      svg.Marker(f.X(static_cast<double>(k)) + offset, f.Y(*v), static_cast<int>(s), Colour(s));
    }
  }
  svg.Raw("</svg>\n");

  DrawYAxis(svg, f, y.ticks, plot.y_label);
  DrawXAxis(svg, f, CategoryPositions(f, n), plot.categories, rotated, plot.x_label);
  return svg.Finish();
}

}  // namespace plavis::analysis::plot
