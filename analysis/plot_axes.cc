#include "analysis/plot_axes.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace plavis::analysis::plot {
namespace {

constexpr double kLegendGap = 6, kLegendSpacing = 16;

double EntryWidth(const Legend& legend, const std::string& name) {
  return legend.sample + kLegendGap + TextWidth(name, kTickSize);
}

}  // namespace

Ticks NiceTicks(double lo, double hi, bool inside) {
  const double raw = (hi - lo) / 5;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double factor = norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10;
  const double step = factor * magnitude;
  const double eps = 1e-9 * step;
  const double first = inside ? std::ceil(lo / step - 1e-9) : std::floor(lo / step + 1e-9);
  const double last = inside ? std::floor(hi / step + 1e-9) : std::ceil(hi / step - 1e-9);
  Ticks ticks;
  for (double k = first; k <= last + 0.5; ++k) {
    double v = k * step;
    if (std::abs(v) < eps) v = 0;
    ticks.values.push_back(v);
  }
  ticks.decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return ticks;
}

YScale MakeYScale(double data_lo, double data_hi, std::optional<double> user_lo,
                  std::optional<double> user_hi) {
  double lo = user_lo.value_or(data_lo);
  double hi = user_hi.value_or(data_hi);
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (lo > hi) {  // a user bound beyond the data: the data side follows it
    if (user_lo && !user_hi) {
      hi = lo;
    } else if (user_hi && !user_lo) {
      lo = hi;
    } else {
      std::swap(lo, hi);
    }
  }
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double half = lo == 0 ? 1 : 0.1 * std::abs(lo);
    if (!user_lo) lo -= half;
    if (!user_hi) hi += half;
    if (hi - lo < 1e-12) lo -= half, hi += half;
  }
  YScale scale;
  const bool fixed = user_lo.has_value() && user_hi.has_value();
  scale.ticks = NiceTicks(lo, hi, fixed);
  // With one bound given, the ticks enclose the data on the other side only.
  const double slack = 1e-9 * (hi - lo);
  auto& v = scale.ticks.values;
  std::erase_if(
      v, [&](double t) { return (user_lo && t < lo - slack) || (user_hi && t > hi + slack); });
  scale.lo = user_lo ? lo : v.front();
  scale.hi = user_hi ? hi : v.back();
  return scale;
}

std::string Frame::Clip() const {
  const std::string box = SvgNumber(left) + " " + SvgNumber(top) + " " + SvgNumber(right - left) +
                          " " + SvgNumber(bottom - top);
  return "<svg x=\"" + SvgNumber(left) + "\" y=\"" + SvgNumber(top) + "\" width=\"" +
         SvgNumber(right - left) + "\" height=\"" + SvgNumber(bottom - top) + "\" viewBox=\"" +
         box + "\" overflow=\"hidden\">\n";
}

std::vector<std::string> TickLabels(const Ticks& ticks) {
  std::vector<std::string> labels;
  for (double v : ticks.values) labels.push_back(Label(v, ticks.decimals));
  return labels;
}

double LeftFor(const std::vector<std::string>& y_tick_labels) {
  return std::max(kMinLeft, kLeftBeyondTicks + WidestLabel(y_tick_labels, kTickSize));
}

Legend LayoutLegend(const std::vector<std::string>& names, bool line_sample, double available) {
  Legend legend;
  legend.sample = line_sample ? 26 : 10;
  if (names.size() < 2) return legend;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double w = EntryWidth(legend, names[i]);
    if (legend.rows.empty() || legend.row_widths.back() + kLegendSpacing + w > available) {
      legend.rows.push_back({i});
      legend.row_widths.push_back(w);
    } else {
      legend.rows.back().push_back(i);
      legend.row_widths.back() += kLegendSpacing + w;
    }
  }
  return legend;
}

double TopFor(const Legend& legend) {
  return kTop + kLegendRow * static_cast<double>(legend.rows.size());
}

void DrawLegend(Svg& svg, const Legend& legend, const std::vector<std::string>& names,
                double centre_x, bool line_sample) {
  for (std::size_t r = 0; r < legend.rows.size(); ++r) {
    const double y = kTop - 2 + kLegendRow * static_cast<double>(r);
    double x = centre_x - legend.row_widths[r] / 2;
    for (std::size_t i : legend.rows[r]) {
      if (line_sample) svg.Line(x, y, x + legend.sample, y, Colour(i), 1.8);
      svg.Marker(x + legend.sample / 2, y, static_cast<int>(i), Colour(i));
      svg.Text(x + legend.sample + kLegendGap, y + CentreToBaseline(kTickSize), names[i], kTickSize,
               "start");
      x += EntryWidth(legend, names[i]) + kLegendSpacing;
    }
  }
}

void DrawGrid(Svg& svg, const Frame& f, const Ticks& ticks) {
  for (double v : ticks.values) {
    svg.Line(f.left, f.Y(v), f.right, f.Y(v), "#e6e6e6", 1);
  }
}

void DrawYAxis(Svg& svg, const Frame& f, const Ticks& ticks, const std::string& label) {
  svg.Line(f.left, f.top, f.left, f.bottom, "#000000", 1);
  const auto labels = TickLabels(ticks);
  for (std::size_t i = 0; i < ticks.values.size(); ++i) {
    const double y = f.Y(ticks.values[i]);
    svg.Line(f.left - kTickLength, y, f.left, y, "#000000", 1);
    svg.Text(f.left - kTickLength - 3, y + CentreToBaseline(kTickSize), labels[i], kTickSize,
             "end");
  }
  if (!label.empty()) {
    const double centre = (f.top + f.bottom) / 2;
    svg.RotatedText(20, centre, -90, label, FitSize(label, f.bottom - f.top + 30, kLabelSize),
                    "middle");
  }
}

double BottomFor(const std::vector<std::string>& labels, bool rotated) {
  if (!rotated) return kBottom;
  return kTickLength + 4 + 0.71 * WidestLabel(labels, kTickSize) + 0.3 * kTickSize + 30;
}

/// The x axis: its line, a tick at every position, and the labels of those with a non-empty
/// label; horizontal labels are centred under their tick, rotated ones end at it.
void DrawXAxis(Svg& svg, const Frame& f, const std::vector<double>& positions,
               const std::vector<std::string>& labels, bool rotated, const std::string& title) {
  svg.Line(f.left, f.bottom, f.right, f.bottom, "#000000", 1);
  double lowest = f.bottom + 19;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double x = positions[i];
    svg.Line(x, f.bottom, x, f.bottom + kTickLength, "#000000", 1);
    if (labels[i].empty()) continue;
    if (rotated) {
      const double y = f.bottom + kTickLength + 4;
      svg.RotatedText(x + 3, y + 0.3 * kTickSize, -45, labels[i], kTickSize, "end");
      lowest = std::max(lowest, y + 0.71 * TextWidth(labels[i], kTickSize) + 0.3 * kTickSize);
    } else {
      svg.Text(x, f.bottom + 19, labels[i], kTickSize, "middle");
    }
  }
  if (!title.empty()) {
    svg.Text((f.left + f.right) / 2, lowest + 22, title,
             FitSize(title, f.right - f.left + 40, kLabelSize), "middle");
  }
}

bool Usable(const std::optional<double>& v) { return v.has_value() && std::isfinite(*v); }

std::vector<std::string> ThinLabels(const std::vector<double>& positions,
                                    std::vector<std::string> labels) {
  for (std::size_t every = 1; every < labels.size(); ++every) {
    bool fits = true;
    for (std::size_t i = every; i < labels.size() && fits; i += every) {
      const double needed =
          (TextWidth(labels[i], kTickSize) + TextWidth(labels[i - every], kTickSize)) / 2 + 6;
      fits = std::abs(positions[i] - positions[i - every]) >= needed;
    }
    if (fits) {
      for (std::size_t i = 0; i < labels.size(); ++i) {
        if (i % every != 0) labels[i].clear();
      }
      return labels;
    }
  }
  for (std::size_t i = 1; i < labels.size(); ++i) labels[i].clear();
  return labels;
}

CategoryLayout CategoryFrame(const std::vector<std::string>& categories, const YScale& y,
                             double width, double height, double top) {
  const std::size_t n = std::max<std::size_t>(categories.size(), 1);
  CategoryLayout layout;
  Frame& f = layout.frame;
  f.left = LeftFor(TickLabels(y.ticks));
  f.right = width - kRight;
  f.top = top;
  layout.band = (f.right - f.left) / static_cast<double>(n);
  layout.rotated = WidestLabel(categories, kTickSize) > layout.band - 4;
  f.bottom = height - BottomFor(categories, layout.rotated);
  f.x_lo = -0.5;
  f.x_hi = static_cast<double>(n) - 0.5;
  f.y_lo = y.lo - Pad(y.lo, y.hi);
  f.y_hi = y.hi + Pad(y.lo, y.hi);
  return layout;
}

std::vector<double> CategoryPositions(const Frame& f, std::size_t n) {
  std::vector<double> positions;
  for (std::size_t k = 0; k < n; ++k) positions.push_back(f.X(static_cast<double>(k)));
  return positions;
}

}  // namespace plavis::analysis::plot
