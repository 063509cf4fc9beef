#include "analysis/plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis::plot {
namespace {

// Text sizes (px). 12 px tick labels stay legible when the HTML report is printed.
constexpr double kTitleSize = 14;
constexpr double kLabelSize = 13;
constexpr double kTickSize = 12;
// Average advance of a sans-serif glyph in em: Helvetica is about 0.55, DejaVu Sans about 0.6;
// laying out with the wider value keeps labels apart whichever font the viewer has.
constexpr double kCharEm = 0.6;
constexpr double kTickLength = 5;
constexpr double kMarkerRadius = 4.2;
constexpr const char* kFontFamily = "Helvetica, Arial, 'DejaVu Sans', sans-serif";

// Fixed layout of the axis figures, documented in plot.h (tests compute positions from it).
constexpr double kTop = 40;              // plot area top without a legend
constexpr double kLegendRow = 20;        // height of one legend row
constexpr double kMinLeft = 64;          // plot area left, unless the y tick labels need more
constexpr double kLeftBeyondTicks = 40;  // room for the y axis title and gaps
constexpr double kRight = 16;            // right margin
constexpr double kBottom = 48;           // below the plot area with horizontal x tick labels
constexpr double kPadFraction = 0.04;    // R's xaxs = yaxs = "r"
constexpr double kDodge = 4;             // px between series drawn side by side
constexpr double kMaxDodgeSpread = 12;   // px between the outermost of them

// Okabe & Ito (2008) colour-blind-safe palette, without its yellow (too pale on white).
constexpr std::array<const char*, 7> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                 "#E69F00", "#56B4E9", "#000000"};
constexpr int kShapes = 6;  // circle, square, triangle, diamond, inverted triangle, plus

const char* Colour(std::size_t series) { return kPalette[series % kPalette.size()]; }

/// A coordinate or size in SVG: at most 2 decimals, trailing zeros removed.
std::string Num(double v) {
  std::string s = core::Format("%.2f", v);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

/// A number as printed on a figure, with a typographic minus sign (U+2212).
std::string Label(double v, int decimals) {
  std::string s = core::Format("%.*f", decimals, v);
  if (!s.empty() && s[0] == '-') {
    if (s.find_first_not_of("-0.") == std::string::npos) return s.substr(1);
    return "\u2212" + s.substr(1);
  }
  return s;
}

/// Up to 4 significant digits, for values printed on their own (a cut height).
std::string CompactLabel(double v) {
  std::string s = core::Format("%.4g", v);
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

/// Fewest decimals (≤ 4) that print every value exactly.
int DecimalsFor(const std::vector<double>& values) {
  for (int d = 0; d < 4; ++d) {
    const double scale = std::pow(10.0, d);
    const bool exact = std::all_of(values.begin(), values.end(), [&](double v) {
      return std::abs(v * scale - std::round(v * scale)) < 1e-6 * std::max(1.0, std::abs(v));
    });
    if (exact) return d;
  }
  return 4;
}

std::size_t CodePoints(const std::string& text) {
  return static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

double TextWidth(const std::string& text, double size) {
  return static_cast<double>(CodePoints(text)) * kCharEm * size;
}

/// The font size (≤ `size`, ≥ 8) at which `text` fits in `width` px.
double FitSize(const std::string& text, double width, double size) {
  const double natural = TextWidth(text, size);
  if (natural <= width || natural == 0) return size;
  return std::max(8.0, size * width / natural);
}

/// Offset from a line of text's vertical centre to its baseline.
double CentreToBaseline(double size) { return 0.35 * size; }

/// Tick values at 1, 2 or 5 × 10^k steps, about five over [lo, hi]. `inside` keeps the ticks
/// within [lo, hi] (a range the user fixed); otherwise they enclose it.
struct Ticks {
  std::vector<double> values;
  int decimals = 0;
};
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

/// Data range → nice ticks and the range the axis shows (the user's bounds where given,
/// otherwise the outermost ticks).
struct YScale {
  Ticks ticks;
  double lo = 0, hi = 1;
};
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

/// Accumulates the elements of one <svg>.
class Svg {
 public:
  Svg(double width, double height, const std::string& title) {
    const std::string w = Num(std::ceil(width)), h = Num(std::ceil(height));
    out_ = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h +
           "\" viewBox=\"0 0 " + w + " " + h + "\" font-family=\"" + kFontFamily +
           "\" role=\"img\">\n";
    if (!title.empty()) out_ += "<title>" + Escape(title) + "</title>\n";
    out_ += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  }

  void Text(double x, double y, const std::string& text, double size, const char* anchor,
            const std::string& attributes = {}) {
    out_ += "<text x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" font-size=\"" + Num(size) +
            "\" text-anchor=\"" + anchor + "\"" + attributes + ">" + Escape(text) + "</text>\n";
  }
  /// Text turned by `degrees` (negative = anticlockwise) about its anchor (x, y).
  void RotatedText(double x, double y, double degrees, const std::string& text, double size,
                   const char* anchor) {
    Text(x, y, text, size, anchor,
         " transform=\"rotate(" + Num(degrees) + " " + Num(x) + " " + Num(y) + ")\"");
  }
  void Title(double centre_x, const std::string& title, double width) {
    if (title.empty()) return;
    Text(centre_x, 22, title, FitSize(title, width, kTitleSize), "middle", " font-weight=\"bold\"");
  }
  void Line(double x1, double y1, double x2, double y2, const char* stroke, double width,
            const std::string& attributes = {}) {
    out_ += "<line x1=\"" + Num(x1) + "\" y1=\"" + Num(y1) + "\" x2=\"" + Num(x2) + "\" y2=\"" +
            Num(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" + Num(width) + "\"" +
            attributes + "/>\n";
  }
  void Raw(const std::string& element) { out_ += element; }
  /// Marker of `shape` (0..kShapes-1) centred at (x, y), of about the area of a disc of
  /// radius r; a thin white outline keeps overlapping markers apart.
  void Marker(double x, double y, int shape, const char* fill, double r = kMarkerRadius) {
    const std::string style =
        std::string(" fill=\"") + fill + "\" stroke=\"#ffffff\" stroke-width=\"0.8\"/>\n";
    auto point = [&](double dx, double dy) { return Num(x + dx) + "," + Num(y + dy); };
    std::string d;
    switch (shape % kShapes) {
      case 0:
        out_ += "<circle class=\"marker\" cx=\"" + Num(x) + "\" cy=\"" + Num(y) + "\" r=\"" +
                Num(r) + "\"" + style;
        return;
      case 1: {
        const double s = 0.9 * r;
        d = "M" + point(-s, -s) + "H" + Num(x + s) + "V" + Num(y + s) + "H" + Num(x - s) + "Z";
        break;
      }
      case 2: {
        const double s = 1.3 * r;
        d = "M" + point(0, -s) + "L" + point(0.866 * s, 0.5 * s) + "L" +
            point(-0.866 * s, 0.5 * s) + "Z";
        break;
      }
      case 3: {
        const double s = 1.25 * r;
        d = "M" + point(0, -s) + "L" + point(s, 0) + "L" + point(0, s) + "L" + point(-s, 0) + "Z";
        break;
      }
      case 4: {
        const double s = 1.3 * r;
        d = "M" + point(0, s) + "L" + point(0.866 * s, -0.5 * s) + "L" +
            point(-0.866 * s, -0.5 * s) + "Z";
        break;
      }
      default: {
        const double a = 1.25 * r, b = 0.42 * r;
        d = "M" + point(-b, -a) + "H" + Num(x + b) + "V" + Num(y - b) + "H" + Num(x + a) + "V" +
            Num(y + b) + "H" + Num(x + b) + "V" + Num(y + a) + "H" + Num(x - b) + "V" + Num(y + b) +
            "H" + Num(x - a) + "V" + Num(y - b) + "H" + Num(x - b) + "Z";
        break;
      }
    }
    out_ += "<path class=\"marker\" d=\"" + d + "\"" + style;
  }
  std::string Finish() { return out_ + "</svg>\n"; }

 private:
  std::string out_;
};

/// Plot area in px and the data ranges it shows (already padded).
struct Frame {
  double left = 0, right = 0, top = 0, bottom = 0;
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  double X(double x) const { return left + (x - x_lo) / (x_hi - x_lo) * (right - left); }
  double Y(double y) const { return bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - top); }
  /// Opens a nested <svg> clipping the data to the plot area (no ids, so that several
  /// figures can share one HTML page); close with "</svg>".
  std::string Clip() const {
    const std::string box =
        Num(left) + " " + Num(top) + " " + Num(right - left) + " " + Num(bottom - top);
    return "<svg x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" + Num(right - left) +
           "\" height=\"" + Num(bottom - top) + "\" viewBox=\"" + box + "\" overflow=\"hidden\">\n";
  }
};

double Pad(double lo, double hi) { return kPadFraction * (hi - lo); }

double WidestLabel(const std::vector<std::string>& labels, double size) {
  double widest = 0;
  for (const auto& label : labels) widest = std::max(widest, TextWidth(label, size));
  return widest;
}

std::vector<std::string> TickLabels(const Ticks& ticks) {
  std::vector<std::string> labels;
  for (double v : ticks.values) labels.push_back(Label(v, ticks.decimals));
  return labels;
}

double LeftFor(const std::vector<std::string>& y_tick_labels) {
  return std::max(kMinLeft, kLeftBeyondTicks + WidestLabel(y_tick_labels, kTickSize));
}

/// Legend entries laid out in centred rows above the plot area.
struct Legend {
  std::vector<std::vector<std::size_t>> rows;
  std::vector<double> row_widths;
  double sample = 0;  ///< width of the marker (and line) sample
};
constexpr double kLegendGap = 6, kLegendSpacing = 16;

double EntryWidth(const Legend& legend, const std::string& name) {
  return legend.sample + kLegendGap + TextWidth(name, kTickSize);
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

/// Light horizontal grid lines at the y ticks, under the data.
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

/// Room below the plot area for x tick labels (horizontal, or turned by 45° when `rotated`)
/// and the x axis title.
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

/// Horizontal shift of series `index` of `count` when series are drawn side by side.
double DodgeOffset(std::size_t index, std::size_t count, double step) {
  return (static_cast<double>(index) - (static_cast<double>(count) - 1) / 2) * step;
}

bool Usable(const std::optional<double>& v) { return v.has_value() && std::isfinite(*v); }

/// Removes labels (keeping the ticks) until the remaining ones are at least 6 px apart.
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

/// Colour of a heatmap cell for t ∈ [0, 1]: white, then ColorBrewer's "Blues" to #08306b.
std::array<double, 3> BlueScale(double t) {
  static constexpr std::array<std::array<double, 3>, 9> kStops = {{{255, 255, 255},
                                                                   {222, 235, 247},
                                                                   {198, 219, 239},
                                                                   {158, 202, 225},
                                                                   {107, 174, 214},
                                                                   {66, 146, 198},
                                                                   {33, 113, 181},
                                                                   {8, 81, 156},
                                                                   {8, 48, 107}}};
  t = std::clamp(t, 0.0, 1.0) * (kStops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(t), kStops.size() - 2);
  const double u = t - static_cast<double>(i);
  std::array<double, 3> rgb{};
  for (int c = 0; c < 3; ++c) rgb[c] = kStops[i][c] + u * (kStops[i + 1][c] - kStops[i][c]);
  return rgb;
}

std::string Hex(const std::array<double, 3>& rgb) {
  return core::Format("#%02x%02x%02x", static_cast<int>(std::lround(rgb[0])),
                      static_cast<int>(std::lround(rgb[1])), static_cast<int>(std::lround(rgb[2])));
}

/// WCAG relative luminance, to choose white or black text on a cell.
double Luminance(const std::array<double, 3>& rgb) {
  auto linear = [](double c) {
    c /= 255;
    return c <= 0.03928 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  return 0.2126 * linear(rgb[0]) + 0.7152 * linear(rgb[1]) + 0.0722 * linear(rgb[2]);
}

}  // namespace

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        // XML 1.0 forbids the other C0 control characters even as references.
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t' || c == '\n' || c == '\r') {
          out += c;
        }
    }
  }
  return out;
}

std::string RenderLinePlot(const LinePlot& plot) {
  std::vector<double> xs = plot.x_ticks;
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
  std::vector<std::string> names;
  for (const auto& s : plot.series) {
    if (s.y.size() != s.x.size() || (!s.low.empty() && s.low.size() != s.x.size()) ||
        (!s.high.empty() && s.high.size() != s.x.size())) {
      throw core::InputError("line plot '" + plot.title + "': series '" + s.name +
                             "' has x, y, low and high of different lengths");
    }
    names.push_back(s.name);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i])) continue;
      if (plot.x_ticks.empty()) xs.push_back(s.x[i]);
      for (const auto* column : {&s.y, &s.low, &s.high}) {
        if (column->empty() || !Usable((*column)[i])) continue;
        y_lo = std::min(y_lo, *(*column)[i]);
        y_hi = std::max(y_hi, *(*column)[i]);
      }
    }
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());

  const YScale y = MakeYScale(y_lo, y_hi, plot.y_min, plot.y_max);
  const auto y_labels = TickLabels(y.ticks);
  const double width = plot.width, height = plot.height;
  const Legend legend = LayoutLegend(names, true, width - 2 * kRight);

  Frame f;
  f.left = LeftFor(y_labels);
  f.right = width - kRight;
  f.top = TopFor(legend);
  f.bottom = height - kBottom;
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

  Svg svg(width, height, plot.title);
  svg.Title(width / 2, plot.title, width - 16);
  DrawLegend(svg, legend, names, (f.left + f.right) / 2, true);
  DrawGrid(svg, f, y.ticks);

  // With error bars, series are drawn side by side so that bars at the same x stay apart.
  const bool has_bars = std::any_of(plot.series.begin(), plot.series.end(), [](const Series& s) {
    return std::any_of(s.low.begin(), s.low.end(), Usable) ||
           std::any_of(s.high.begin(), s.high.end(), Usable);
  });
  const double dodge =
      has_bars && plot.series.size() > 1
          ? std::min(kDodge, kMaxDodgeSpread / static_cast<double>(plot.series.size() - 1))
          : 0;

  svg.Raw(f.Clip());
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    const char* colour = Colour(k);
    const double shift = DodgeOffset(k, plot.series.size(), dodge);
    auto px = [&](double x) { return f.X(x) + shift; };
    std::string d;
    bool pen_down = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !Usable(s.y[i])) {
        pen_down = false;
        continue;
      }
      d += pen_down ? 'L' : 'M';
      d += Num(px(s.x[i])) + "," + Num(f.Y(*s.y[i]));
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
  svg.Raw("</svg>\n");

  DrawYAxis(svg, f, y.ticks, plot.y_label);
  std::vector<double> positions;
  std::vector<std::string> x_labels;
  const int x_decimals = DecimalsFor(xs);
  for (double x : xs) {
    positions.push_back(f.X(x));
    x_labels.push_back(Label(x, x_decimals));
  }
  DrawXAxis(svg, f, positions, ThinLabels(positions, x_labels), false, plot.x_label);
  return svg.Finish();
}

std::string RenderHeatmap(const Heatmap& heatmap) {
  const Eigen::Index n = heatmap.values.rows(), m = heatmap.values.cols();
  if (static_cast<Eigen::Index>(heatmap.row_labels.size()) != n ||
      static_cast<Eigen::Index>(heatmap.column_labels.size()) != m) {
    throw core::InputError(
        core::Format("heatmap '%s': %zu row and %zu column labels for a %ld x %ld matrix",
                     heatmap.title.c_str(), heatmap.row_labels.size(), heatmap.column_labels.size(),
                     static_cast<long>(n), static_cast<long>(m)));
  }
  if (heatmap.cell < 8) {
    throw core::InputError(core::Format("heatmap '%s': cell size %d px is below 8",
                                        heatmap.title.c_str(), heatmap.cell));
  }
  const double cell = heatmap.cell;
  const double row_label_width = WidestLabel(heatmap.row_labels, kTickSize);
  const double column_label_width = WidestLabel(heatmap.column_labels, kTickSize);
  const bool rotate_columns = column_label_width > cell - 4;

  const double grid_w = cell * static_cast<double>(m), grid_h = cell * static_cast<double>(n);
  const double margin = std::max(48.0, 40 + row_label_width);
  const double width =
      std::max(margin + grid_w + kRight, TextWidth(heatmap.title, kTitleSize) + 24);
  // Under a title wider than the matrix, the matrix and its labels are centred.
  const double left = margin + (width - (margin + grid_w + kRight)) / 2;
  const double top = kTop;
  const double bottom = top + grid_h;
  const double labels_end = rotate_columns ? bottom + 6 + column_label_width : bottom + 19;
  const double height = labels_end + (heatmap.column_axis.empty() ? 10 : 30);

  // Colour scale: each value over the largest of its row (or of the matrix).
  Eigen::VectorXd scale(n);
  const double global = n * m > 0 ? heatmap.values.maxCoeff() : 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    scale(i) = heatmap.row_normalised && m > 0 ? heatmap.values.row(i).maxCoeff() : global;
  }

  Svg svg(width, height, heatmap.title);
  svg.Title(width / 2, heatmap.title, width - 16);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      const double v = heatmap.values(i, j);
      const double t = std::isfinite(v) && scale(i) > 0 ? v / scale(i) : 0;
      const auto rgb = BlueScale(t);
      const double x = left + cell * static_cast<double>(j);
      const double y = top + cell * static_cast<double>(i);
      const std::string value = std::isfinite(v) ? Label(v, heatmap.decimals) : "NA";
      svg.Raw("<rect class=\"cell\" x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" width=\"" +
              Num(cell) + "\" height=\"" + Num(cell) + "\" fill=\"" + Hex(rgb) +
              "\" stroke=\"#d9d9d9\" stroke-width=\"0.5\"><title>" +
              Escape(heatmap.row_labels[i] + " \u2192 " + heatmap.column_labels[j] + ": " + value) +
              "</title></rect>\n");
      if (v == 0) continue;
      const double size = FitSize(value, cell - 4, kTickSize);
      const char* ink = Luminance(rgb) < 0.3 ? "#ffffff" : "#000000";
      svg.Text(x + cell / 2, y + cell / 2 + CentreToBaseline(size), value, size, "middle",
               std::string(" class=\"count\" fill=\"") + ink + "\"");
    }
  }
  // Correct responses: cells whose response label is the stimulus label.
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      if (heatmap.row_labels[i] != heatmap.column_labels[j]) continue;
      // A black ring with a white one inside shows on dark and on white cells alike.
      const double x = left + cell * static_cast<double>(j),
                   y = top + cell * static_cast<double>(i);
      svg.Raw("<rect class=\"diagonal\" x=\"" + Num(x + 1) + "\" y=\"" + Num(y + 1) +
              "\" width=\"" + Num(cell - 2) + "\" height=\"" + Num(cell - 2) +
              "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"2\"/>\n");
      svg.Raw("<rect x=\"" + Num(x + 2.5) + "\" y=\"" + Num(y + 2.5) + "\" width=\"" +
              Num(cell - 5) + "\" height=\"" + Num(cell - 5) +
              "\" fill=\"none\" stroke=\"#ffffff\" stroke-width=\"1\"/>\n");
    }
  }
  svg.Raw("<rect x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" + Num(grid_w) +
          "\" height=\"" + Num(grid_h) +
          "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"/>\n");

  for (Eigen::Index i = 0; i < n; ++i) {
    svg.Text(left - 6, top + cell * (i + 0.5) + CentreToBaseline(kTickSize), heatmap.row_labels[i],
             kTickSize, "end");
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    const double x = left + cell * (j + 0.5);
    if (rotate_columns) {
      svg.RotatedText(x + CentreToBaseline(kTickSize), bottom + 6, -90, heatmap.column_labels[j],
                      kTickSize, "end");
    } else {
      svg.Text(x, bottom + 19, heatmap.column_labels[j], kTickSize, "middle");
    }
  }
  if (!heatmap.row_axis.empty()) {
    svg.RotatedText(left - 14 - row_label_width, top + grid_h / 2, -90, heatmap.row_axis,
                    FitSize(heatmap.row_axis, grid_h + 20, kLabelSize), "middle");
  }
  if (!heatmap.column_axis.empty()) {
    svg.Text(left + grid_w / 2, labels_end + 20, heatmap.column_axis,
             FitSize(heatmap.column_axis, grid_w + 40, kLabelSize), "middle");
  }
  return svg.Finish();
}

std::string RenderDendrogram(const DendrogramPlot& plot) {
  const Dendrogram& tree = plot.tree;
  const std::size_t n = tree.order.size();
  auto fail = [&](const std::string& what) {
    throw core::InputError("dendrogram '" + plot.title + "': " + what);
  };
  if (n == 0) fail("no leaves");
  if (!tree.labels.empty() && tree.labels.size() != n) fail("labels and order differ in length");
  if (tree.merge.size() != n - 1 || tree.height.size() != n - 1) {
    fail(core::Format("%zu leaves need %zu merges and heights, got %zu and %zu", n, n - 1,
                      tree.merge.size(), tree.height.size()));
  }
  std::vector<std::string> labels = tree.labels;
  if (labels.empty()) {
    for (std::size_t i = 1; i <= n; ++i) labels.push_back(std::to_string(i));
  }
  // Leaf x positions (in slots 0..n-1) from the order; each merge at the mean of its children.
  std::vector<double> leaf_slot(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    const int leaf = tree.order[k];
    if (leaf < 1 || leaf > static_cast<int>(n) || leaf_slot[leaf - 1] >= 0) {
      fail("order is not a permutation of 1..n");
    }
    leaf_slot[leaf - 1] = static_cast<double>(k);
  }
  std::vector<double> merge_slot(n - 1);
  auto child_slot = [&](int child, std::size_t row) {
    if (child < 0 && -child <= static_cast<int>(n)) return leaf_slot[-child - 1];
    if (child > 0 && child <= static_cast<int>(row)) return merge_slot[child - 1];
    fail(core::Format("merge row %zu refers to %d", row + 1, child));
    return 0.0;
  };
  double max_height = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!std::isfinite(tree.height[i])) fail(core::Format("height %zu is not finite", i + 1));
    merge_slot[i] = (child_slot(tree.merge[i][0], i) + child_slot(tree.merge[i][1], i)) / 2;
    max_height = std::max(max_height, tree.height[i]);
  }
  if (plot.cut_height) max_height = std::max(max_height, *plot.cut_height);
  double min_height = 0;
  for (double h : tree.height) min_height = std::min(min_height, h);

  // Classes below the cut (R's cutree(h)): a merge is kept when its height and those of the
  // merges inside it are ≤ the cut; class roots are kept merges whose parent is not kept.
  std::vector<int> merge_class(n - 1, -1);
  std::string cut_classes;
  if (plot.cut_height) {
    std::vector<bool> kept(n - 1);
    std::vector<int> parent(n - 1, -1);
    int merges_kept = 0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      kept[i] = tree.height[i] <= *plot.cut_height;
      for (int child : tree.merge[i]) {
        if (child > 0) {
          kept[i] = kept[i] && kept[child - 1];
          parent[child - 1] = static_cast<int>(i);
        }
      }
      merges_kept += kept[i] ? 1 : 0;
    }
    // Colour the class roots from left to right; their members inherit the colour (parents
    // come after their children in `merge`, so walk it backwards).
    std::vector<std::size_t> roots;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      if (kept[i] && (parent[i] < 0 || !kept[parent[i]])) roots.push_back(i);
    }
    std::sort(roots.begin(), roots.end(),
              [&](std::size_t a, std::size_t b) { return merge_slot[a] < merge_slot[b]; });
    for (std::size_t r = 0; r < roots.size(); ++r) merge_class[roots[r]] = static_cast<int>(r);
    for (std::size_t i = n - 1; i-- > 0;) {
      if (kept[i] && merge_class[i] < 0) merge_class[i] = merge_class[parent[i]];
    }
    const int classes = static_cast<int>(n) - merges_kept;
    cut_classes = core::Format("%d %s", classes, classes == 1 ? "class" : "classes");
  }

  const Ticks ticks =
      NiceTicks(min_height, max_height > min_height ? max_height : min_height + 1, false);
  const double step = (plot.width - kMinLeft - kRight) / static_cast<double>(n);
  const double widest_leaf = WidestLabel(labels, kTickSize);
  const bool rotate_leaves = widest_leaf > step - 4;
  const std::string cut_label = plot.cut_height ? "h = " + CompactLabel(*plot.cut_height) : "";

  Frame f;
  f.left = LeftFor(TickLabels(ticks));
  f.right = plot.width - kRight -
            (plot.cut_height
                 ? 6 + std::max(TextWidth(cut_label, kTickSize), TextWidth(cut_classes, kTickSize))
                 : 0);
  f.top = kTop;
  f.bottom = plot.height - (rotate_leaves ? 16 + widest_leaf : 28);
  f.x_lo = -0.5;
  f.x_hi = static_cast<double>(n) - 0.5;
  f.y_lo = ticks.values.front();
  f.y_hi = ticks.values.back();

  Svg svg(plot.width, plot.height, plot.title);
  svg.Title(plot.width / 2.0, plot.title, plot.width - 16);
  DrawYAxis(svg, f, ticks, plot.y_label);

  auto child_point = [&](int child) {
    if (child < 0) return std::array<double, 2>{f.X(leaf_slot[-child - 1]), f.Y(0)};
    return std::array<double, 2>{f.X(merge_slot[child - 1]), f.Y(tree.height[child - 1])};
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const auto a = child_point(tree.merge[i][0]);
    const auto b = child_point(tree.merge[i][1]);
    const char* colour =
        merge_class[i] >= 0 ? Colour(static_cast<std::size_t>(merge_class[i])) : "#000000";
    svg.Raw("<path class=\"link\" d=\"M" + Num(a[0]) + " " + Num(a[1]) + " V" +
            Num(f.Y(tree.height[i])) + " H" + Num(b[0]) + " V" + Num(b[1]) +
            "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/>\n");
  }
  for (std::size_t k = 0; k < n; ++k) {
    const int leaf = tree.order[k];
    const double x = f.X(static_cast<double>(k));
    if (rotate_leaves) {
      svg.RotatedText(x + CentreToBaseline(kTickSize), f.Y(0) + 6, -90, labels[leaf - 1], kTickSize,
                      "end");
    } else {
      svg.Text(x, f.Y(0) + 18, labels[leaf - 1], kTickSize, "middle");
    }
  }
  if (plot.cut_height) {
    const double y = f.Y(*plot.cut_height);
    svg.Line(f.left, y, f.right, y, "#444444", 1.2, " stroke-dasharray=\"6 4\" class=\"cut\"");
    svg.Text(f.right + 6, y - 3, cut_label, kTickSize, "start");
    svg.Text(f.right + 6, y + 3 + 0.75 * kTickSize, cut_classes, kTickSize, "start",
             " fill=\"#444444\"");
  }
  return svg.Finish();
}

/// The plot area of a figure with one band per category on x (dot plots, box plots): y from
/// the scale with its padding, x from −0.5 to n − 0.5, the band width in px, and whether the
/// category labels must be turned to fit their bands.
struct CategoryLayout {
  Frame frame;
  double band = 0;
  bool rotated = false;
};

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
  std::vector<double> positions;
  for (std::size_t k = 0; k < n; ++k) positions.push_back(f.X(static_cast<double>(k)));
  DrawXAxis(svg, f, positions, plot.categories, rotated, plot.x_label);
  return svg.Finish();
}

double Quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) throw core::InputError("quantile of no values");
  if (!(p >= 0 && p <= 1)) throw core::InputError(core::Format("quantile %g is outside [0, 1]", p));
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto j = static_cast<std::size_t>(std::floor(h));
  if (j + 1 >= sorted.size()) return sorted.back();
  return sorted[j] + (h - static_cast<double>(j)) * (sorted[j + 1] - sorted[j]);
}

BoxStats ComputeBoxStats(std::vector<double> values) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  if (values.empty()) throw core::InputError("box plot statistics of no finite value");
  std::sort(values.begin(), values.end());
  BoxStats b;
  b.n = values.size();
  b.q1 = Quantile(values, 0.25);
  b.median = Quantile(values, 0.5);
  b.q3 = Quantile(values, 0.75);
  const double reach = 1.5 * (b.q3 - b.q1);
  // A small relative slack so that a value on a fence computed with rounding stays inside.
  const double slack = 1e-12 * std::max({1.0, std::abs(b.q1), std::abs(b.q3)});
  const double low_fence = b.q1 - reach - slack, high_fence = b.q3 + reach + slack;
  b.whisker_low = b.q1;
  b.whisker_high = b.q3;
  for (double v : values) {
    if (v < low_fence || v > high_fence) {
      b.outliers.push_back(v);
    } else {
      b.whisker_low = std::min(b.whisker_low, v);
      b.whisker_high = std::max(b.whisker_high, v);
    }
  }
  return b;
}

namespace {

constexpr const char* kBoxFill = "#dcebf7";
constexpr double kMaxBoxWidth = 48;
constexpr double kOutlierRadius = 3;
constexpr double kPointLabelSize = 10;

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

}  // namespace

std::string RenderBoxPlot(const BoxPlot& plot) {
  const std::size_t n = plot.categories.size();
  if (plot.values.size() != n) {
    throw core::InputError(core::Format("box plot '%s': %zu samples for %zu categories",
                                        plot.title.c_str(), plot.values.size(), n));
  }
  std::vector<std::optional<BoxStats>> stats(n);
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& v = plot.values[k];
    if (std::none_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) continue;
    stats[k] = ComputeBoxStats(v);
    const BoxStats& b = *stats[k];
    y_lo = std::min({y_lo, b.whisker_low, b.outliers.empty() ? b.whisker_low : b.outliers.front()});
    y_hi =
        std::max({y_hi, b.whisker_high, b.outliers.empty() ? b.whisker_high : b.outliers.back()});
  }
  const YScale y = MakeYScale(y_lo, y_hi, plot.y_min, plot.y_max);
  const double width = plot.width, height = plot.height;

  const auto [f, band, rotated] = CategoryFrame(plot.categories, y, width, height, kTop);

  Svg svg(width, height, plot.title);
  svg.Title(width / 2, plot.title, width - 16);
  DrawGrid(svg, f, y.ticks);
  svg.Raw(f.Clip());
  const char* colour = Colour(0);
  const double box_width = std::min(0.5 * band, kMaxBoxWidth);
  for (std::size_t k = 0; k < n; ++k) {
    if (!stats[k]) continue;
    const BoxStats& b = *stats[k];
    const double cx = f.X(static_cast<double>(k));
    const double half = box_width / 2, cap = box_width / 4;
    // Whiskers first, so that the box covers their ends.
    for (const auto& [from, to] :
         {std::pair{b.q3, b.whisker_high}, std::pair{b.q1, b.whisker_low}}) {
      svg.Line(cx, f.Y(from), cx, f.Y(to), colour, 1.2, " class=\"whisker\"");
      svg.Line(cx - cap, f.Y(to), cx + cap, f.Y(to), colour, 1.2);
    }
    svg.Raw("<rect class=\"box\" x=\"" + Num(cx - half) + "\" y=\"" + Num(f.Y(b.q3)) +
            "\" width=\"" + Num(box_width) + "\" height=\"" + Num(f.Y(b.q1) - f.Y(b.q3)) +
            "\" fill=\"" + kBoxFill + "\" stroke=\"" + colour + "\" stroke-width=\"1.2\"><title>" +
            Escape(BoxSummary(plot.categories[k], b)) + "</title></rect>\n");
    svg.Line(cx - half, f.Y(b.median), cx + half, f.Y(b.median), "#000000", 2, " class=\"median\"");
    for (double v : b.outliers) {
      svg.Raw("<circle class=\"outlier\" cx=\"" + Num(cx) + "\" cy=\"" + Num(f.Y(v)) + "\" r=\"" +
              Num(kOutlierRadius) + "\" fill=\"none\" stroke=\"" + colour +
              "\" stroke-width=\"1.2\"/>\n");
    }
  }
  svg.Raw("</svg>\n");

  DrawYAxis(svg, f, y.ticks, plot.y_label);
  std::vector<double> positions;
  for (std::size_t k = 0; k < n; ++k) positions.push_back(f.X(static_cast<double>(k)));
  DrawXAxis(svg, f, positions, plot.categories, rotated, plot.x_label);
  return svg.Finish();
}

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
