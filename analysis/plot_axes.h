#pragma once
// Layout of the axis figures (internal to the plot_*.cc files): nice ticks and scales, the plot
// area and its pixel mapping, the legend, the axes and grid, and the category bands of the dot
// and box plots. The fixed layout is documented at the top of plot.h (tests compute positions
// from it).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "analysis/plot_svg.h"

namespace plavis::analysis::plot {

inline constexpr double kTop = 40;        // plot area top without a legend
inline constexpr double kLegendRow = 20;  // height of one legend row
inline constexpr double kMinLeft = 64;    // plot area left, unless the y tick labels need more
inline constexpr double kLeftBeyondTicks = 40;  // room for the y axis title and gaps
inline constexpr double kRight = 16;            // right margin
inline constexpr double kBottom = 48;           // below the plot area with horizontal x tick labels
inline constexpr double kPadFraction = 0.04;    // R's xaxs = yaxs = "r"
inline constexpr double kDodge = 4;             // px between series drawn side by side
inline constexpr double kMaxDodgeSpread = 12;   // px between the outermost of them

/// Tick values at 1, 2 or 5 × 10^k steps, about five over [lo, hi], and the decimals their
/// labels need.
struct Ticks {
  std::vector<double> values;
  int decimals = 0;
};
/// `inside` keeps the ticks within [lo, hi] (a range the user fixed); otherwise they enclose it.
Ticks NiceTicks(double lo, double hi, bool inside);

/// Data range → nice ticks and the range the axis shows (the user's bounds where given,
/// otherwise the outermost ticks).
struct YScale {
  Ticks ticks;
  double lo = 0, hi = 1;
};
YScale MakeYScale(double data_lo, double data_hi, std::optional<double> user_lo,
                  std::optional<double> user_hi);

/// Plot area in px and the data ranges it shows (already padded).
struct Frame {
  double left = 0, right = 0, top = 0, bottom = 0;
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  double X(double x) const { return left + (x - x_lo) / (x_hi - x_lo) * (right - left); }
  double Y(double y) const { return bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - top); }
  /// Opens a nested <svg> clipping the data to the plot area (no ids, so that several
  /// figures can share one HTML page); close with "</svg>".
  std::string Clip() const;
};

/// The padding of a data range on each side (R's xaxs = yaxs = "r").
inline double Pad(double lo, double hi) { return kPadFraction * (hi - lo); }
std::vector<std::string> TickLabels(const Ticks& ticks);
/// Left edge of the plot area for these y tick labels.
double LeftFor(const std::vector<std::string>& y_tick_labels);

/// Legend entries laid out in centred rows above the plot area.
struct Legend {
  std::vector<std::vector<std::size_t>> rows;
  std::vector<double> row_widths;
  double sample = 0;  ///< width of the marker (and line) sample
};
/// No rows for fewer than two names.
Legend LayoutLegend(const std::vector<std::string>& names, bool line_sample, double available);
/// Top of the plot area under the legend.
double TopFor(const Legend& legend);
void DrawLegend(Svg& svg, const Legend& legend, const std::vector<std::string>& names,
                double centre_x, bool line_sample);

/// Light horizontal grid lines at the y ticks, under the data.
void DrawGrid(Svg& svg, const Frame& f, const Ticks& ticks);
void DrawYAxis(Svg& svg, const Frame& f, const Ticks& ticks, const std::string& label);
/// Room below the plot area for x tick labels (horizontal, or turned by 45° when `rotated`)
/// and the x axis title.
double BottomFor(const std::vector<std::string>& labels, bool rotated);
/// The x axis: its line, a tick at every position, and the labels of those with a non-empty
/// label; horizontal labels are centred under their tick, rotated ones end at it.
void DrawXAxis(Svg& svg, const Frame& f, const std::vector<double>& positions,
               const std::vector<std::string>& labels, bool rotated, const std::string& title);
/// Removes labels (keeping the ticks) until the remaining ones are at least 6 px apart.
std::vector<std::string> ThinLabels(const std::vector<double>& positions,
                                    std::vector<std::string> labels);

/// Horizontal shift of series `index` of `count` when series are drawn side by side.
inline double DodgeOffset(std::size_t index, std::size_t count, double step) {
  return (static_cast<double>(index) - (static_cast<double>(count) - 1) / 2) * step;
}
/// A value that can be drawn: present and finite.
bool Usable(const std::optional<double>& v);

/// The plot area of a figure with one band per category on x (dot plots, box plots): y from
/// the scale with its padding, x from −0.5 to n − 0.5, the band width in px, and whether the
/// category labels must be turned to fit their bands.
struct CategoryLayout {
  Frame frame;
  double band = 0;
  bool rotated = false;
};
CategoryLayout CategoryFrame(const std::vector<std::string>& categories, const YScale& y,
                             double width, double height, double top);
/// The x positions of the n category centres.
std::vector<double> CategoryPositions(const Frame& f, std::size_t n);

}  // namespace plavis::analysis::plot
