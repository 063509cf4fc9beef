// RenderLinePlot (plot.h): curves with error bars over a numeric x axis.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "analysis/plot.h"
#include "analysis/plot_axes.h"
#include "core/error.h"

namespace plavis::analysis::plot {
namespace {

/// What the axes need from the series: the x positions of the ticks, the y range of the values
/// and error bars, and the series' names.
struct LineData {
  std::vector<double> xs;
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
  std::vector<std::string> names;
};

LineData CollectLineData(const LinePlot& plot) {
  LineData data;
  data.xs = plot.x_ticks;
  for (const auto& s : plot.series) {
    if (s.y.size() != s.x.size() || (!s.low.empty() && s.low.size() != s.x.size()) ||
        (!s.high.empty() && s.high.size() != s.x.size())) {
      throw core::InputError("line plot '" + plot.title + "': series '" + s.name +
                             "' has x, y, low and high of different lengths");
    }
    data.names.push_back(s.name);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i])) continue;
      if (plot.x_ticks.empty()) data.xs.push_back(s.x[i]);
      for (const auto* column : {&s.y, &s.low, &s.high}) {
        if (column->empty() || !Usable((*column)[i])) continue;
        data.y_lo = std::min(data.y_lo, *(*column)[i]);
        data.y_hi = std::max(data.y_hi, *(*column)[i]);
      }
    }
  }
  std::sort(data.xs.begin(), data.xs.end());
  data.xs.erase(std::unique(data.xs.begin(), data.xs.end()), data.xs.end());
  return data;
}

/// The plot area: x from the first to the last tick or data x, y from the scale, both padded.
Frame LineFrame(const LinePlot& plot, const std::vector<double>& xs, const YScale& y,
                const Legend& legend) {
  Frame f;
  f.left = LeftFor(TickLabels(y.ticks));
  f.right = plot.width - kRight;
  f.top = TopFor(legend);
  f.bottom = plot.height - kBottom;
  double x_lo = xs.empty() ? 0 : xs.front(), x_hi = xs.empty() ? 1 : xs.back();
  for (const auto& s : plot.series) {
    for (double x : s.x) {
      if (std::isfinite(x)) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
    }
  }
  if (x_hi <= x_lo) x_lo -= 1, x_hi += 1;
  f.x_lo = x_lo - Pad(x_lo, x_hi);
  f.x_hi = x_hi + Pad(x_lo, x_hi);
  f.y_lo = y.lo - Pad(y.lo, y.hi);
  f.y_hi = y.hi + Pad(y.lo, y.hi);
  return f;
}

/// With error bars, series are drawn side by side so that bars at the same x stay apart: the
/// step between neighbours in px (0 without bars or with one series).
double LineDodge(const LinePlot& plot) {
  const bool has_bars = std::any_of(plot.series.begin(), plot.series.end(), [](const Series& s) {
    return std::any_of(s.low.begin(), s.low.end(), Usable) ||
           std::any_of(s.high.begin(), s.high.end(), Usable);
  });
  return has_bars && plot.series.size() > 1
             ? std::min(kDodge, kMaxDodgeSpread / static_cast<double>(plot.series.size() - 1))
             : 0;
}

/// One series: its line (broken at missing points), its error bars with caps, its markers;
/// every x shifted by `shift` px.
void DrawSeries(Svg& svg, const Frame& f, const Series& s, std::size_t k, double shift) {
  const char* colour = Colour(k);
  auto px = [&](double x) { return f.X(x) + shift; };
  std::string d;
  bool pen_down = false;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !Usable(s.y[i])) {
      pen_down = false;
      continue;
    }
    d += pen_down ? 'L' : 'M';
    d += SvgNumber(px(s.x[i])) + "," + SvgNumber(f.Y(*s.y[i]));
    pen_down = true;
  }
  if (!d.empty()) {
    svg.Raw(std::string("<path class=\"line\" d=\"") + d + "\" fill=\"none\" stroke=\"" + colour +
            "\" stroke-width=\"1.8\" stroke-linejoin=\"round\"/>\n");
  }
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i])) continue;
    const bool has_low = !s.low.empty() && Usable(s.low[i]);
    const bool has_high = !s.high.empty() && Usable(s.high[i]);
    if (!has_low && !has_high) continue;
    const double x = px(s.x[i]);
    const double centre = Usable(s.y[i]) ? *s.y[i] : has_low ? *s.low[i] : *s.high[i];
    const double y1 = f.Y(has_low ? *s.low[i] : centre);
    const double y2 = f.Y(has_high ? *s.high[i] : centre);
    svg.Line(x, y1, x, y2, colour, 1.2, " class=\"error-bar\"");
    if (has_low) svg.Line(x - 4, y1, x + 4, y1, colour, 1.2);
    if (has_high) svg.Line(x - 4, y2, x + 4, y2, colour, 1.2);
  }
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (std::isfinite(s.x[i]) && Usable(s.y[i])) {
      svg.Marker(px(s.x[i]), f.Y(*s.y[i]), static_cast<int>(k), colour);
    }
  }
}

}  // namespace

std::string RenderLinePlot(const LinePlot& plot) {
  const LineData data = CollectLineData(plot);
  const YScale y = MakeYScale(data.y_lo, data.y_hi, plot.y_min, plot.y_max);
  const double width = plot.width, height = plot.height;
  const Legend legend = LayoutLegend(data.names, true, width - 2 * kRight);
  const Frame f = LineFrame(plot, data.xs, y, legend);

  Svg svg(width, height, plot.title);
  svg.Title(width / 2, plot.title, width - 16);
  DrawLegend(svg, legend, data.names, (f.left + f.right) / 2, true);
  DrawGrid(svg, f, y.ticks);
  const double dodge = LineDodge(plot);
  svg.Raw(f.Clip());
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    DrawSeries(svg, f, plot.series[k], k, DodgeOffset(k, plot.series.size(), dodge));
  }
  svg.Raw("</svg>\n");

  DrawYAxis(svg, f, y.ticks, plot.y_label);
  std::vector<double> positions;
  std::vector<std::string> x_labels;
  const int x_decimals = DecimalsFor(data.xs);
  for (double x : data.xs) {
    positions.push_back(f.X(x));
    x_labels.push_back(Label(x, x_decimals));
  }
  DrawXAxis(svg, f, positions, ThinLabels(positions, x_labels), false, plot.x_label);
  return svg.Finish();
}

}  // namespace plavis::analysis::plot
