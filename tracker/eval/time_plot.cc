#include "tracker/eval/time_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "analysis/plot.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {
namespace {

constexpr const char* kFont = "Helvetica, Arial, 'DejaVu Sans', sans-serif";
constexpr std::array<const char*, 7> kColours = {"#000000", "#0072B2", "#D55E00", "#009E73",
                                                 "#CC79A7", "#E69F00", "#56B4E9"};
constexpr std::array<const char*, 4> kDashes = {"", "6 3", "2 2", "8 3 2 3"};

std::string Num(double v) { return core::Format("%.2f", v); }

struct Ticks {
  std::vector<double> values;
  int decimals = 0;
};
/// About five ticks at 1, 2 or 5 × 10^k inside [lo, hi].
Ticks NiceTicks(double lo, double hi) {
  Ticks t;
  const double raw = std::max(hi - lo, 1e-9) / 5;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * magnitude;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
    t.values.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
  }
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return t;
}

std::string TickLabel(double v, int decimals) {
  std::string s = core::Format("%.*f", decimals, v);
  if (s[0] == '-' && s.find_first_not_of("-0.") != std::string::npos) s = "\u2212" + s.substr(1);
  if (s[0] == '-') s = s.substr(1);
  return s;
}

}  // namespace

namespace {

/// The plot's ranges (over every finite value, the values padded by 4 %) and its plotting area.
struct PlotFrame {
  double t_lo = 0, t_hi = 1, y_lo = 0, y_hi = 1;
  int legend_rows = 0;
  double left = 0, right = 0, top = 0, bottom = 0;
  double X(double t) const { return left + (t - t_lo) / (t_hi - t_lo) * (right - left); }
  double Y(double y) const { return bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - top); }
};

PlotFrame FrameOf(const TimePlot& plot) {
  double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
  double y_lo = t_lo, y_hi = -t_lo;
  for (const auto& s : plot.series) {
    if (s.time_s.size() != s.values.size()) {
      throw core::InputError("time plot '" + plot.title + "': series '" + s.name +
                             "' has times and values of different lengths");
    }
    for (std::size_t i = 0; i < s.time_s.size(); ++i) {
      if (!std::isfinite(s.values[i])) continue;
      t_lo = std::min(t_lo, s.time_s[i]);
      t_hi = std::max(t_hi, s.time_s[i]);
      y_lo = std::min(y_lo, s.values[i]);
      y_hi = std::max(y_hi, s.values[i]);
    }
  }
  if (!std::isfinite(t_lo)) t_lo = 0, t_hi = 1, y_lo = 0, y_hi = 1;
  if (t_hi <= t_lo) t_hi = t_lo + 1;
  if (y_hi - y_lo < 1e-9) y_lo -= 1, y_hi += 1;
  const double pad = 0.04 * (y_hi - y_lo);
  y_lo -= pad;
  y_hi += pad;

  PlotFrame f;
  f.t_lo = t_lo;
  f.t_hi = t_hi;
  f.y_lo = y_lo;
  f.y_hi = y_hi;
  f.legend_rows = plot.series.size() > 1 ? 1 : 0;
  f.left = 64;
  f.right = plot.width - 16.0;
  f.top = 40 + 18.0 * f.legend_rows;
  const double strip = plot.labels.empty() ? 0 : 28;
  f.bottom = plot.height - 48 - strip;
  return f;
}

/// Axes, ticks, grid and the axes' titles.
void AppendAxes(const TimePlot& plot, const PlotFrame& f, std::string& s) {
  // Axes, ticks and grid.
  const Ticks yt = NiceTicks(f.y_lo, f.y_hi), tt = NiceTicks(f.t_lo, f.t_hi);
  for (double v : yt.values) {
    s += "<line x1=\"" + Num(f.left) + "\" x2=\"" + Num(f.right) + "\" y1=\"" + Num(f.Y(v)) +
         "\" y2=\"" + Num(f.Y(v)) + "\" stroke=\"#e6e6e6\"/>";
    s += "<text x=\"" + Num(f.left - 8) + "\" y=\"" + Num(f.Y(v) + 4) +
         "\" text-anchor=\"end\" font-size=\"12\">" + TickLabel(v, yt.decimals) + "</text>";
  }
  for (double v : tt.values) {
    s += "<line x1=\"" + Num(f.X(v)) + "\" x2=\"" + Num(f.X(v)) + "\" y1=\"" + Num(f.bottom) +
         "\" y2=\"" + Num(f.bottom + 5) + "\" stroke=\"black\"/>";
    s += "<text x=\"" + Num(f.X(v)) + "\" y=\"" + Num(f.bottom + 18) +
         "\" text-anchor=\"middle\" font-size=\"12\">" + TickLabel(v, tt.decimals) + "</text>";
  }
  s += "<rect x=\"" + Num(f.left) + "\" y=\"" + Num(f.top) + "\" width=\"" + Num(f.right - f.left) +
       "\" height=\"" + Num(f.bottom - f.top) + "\" fill=\"none\" stroke=\"black\"/>";
  s += "<text x=\"" + Num((f.left + f.right) / 2) + "\" y=\"" + Num(f.bottom + 36) +
       "\" text-anchor=\"middle\" font-size=\"13\">time (s)</text>";
  s += "<text transform=\"translate(16 " + Num((f.top + f.bottom) / 2) +
       ") rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">" +
       analysis::plot::Escape(plot.y_label) + "</text>";
}

/// Phoneme labels: boundaries across the plot, boxes in a strip under the axis title.
void AppendLabels(const TimePlot& plot, const PlotFrame& f, std::string& s) {
  const double strip_top = f.bottom + 44;
  for (const auto& l : plot.labels) {
    const double a = f.X(std::max(l.start_s, f.t_lo)), b = f.X(std::min(l.end_s, f.t_hi));
    if (b <= a) continue;
    s += "<line x1=\"" + Num(a) + "\" x2=\"" + Num(a) + "\" y1=\"" + Num(f.top) + "\" y2=\"" +
         Num(f.bottom) + "\" stroke=\"#999\" stroke-dasharray=\"1 3\"/>";
    s += "<rect class=\"label\" x=\"" + Num(a) + "\" y=\"" + Num(strip_top) + "\" width=\"" +
         Num(b - a) + "\" height=\"22\" fill=\"" + (l.text.empty() ? "white" : "#eef3f8") +
         "\" stroke=\"#888\"/>";
    if (!l.text.empty()) {
      const double size =
          std::clamp((b - a) / (0.6 * static_cast<double>(l.text.size())), 8.0, 12.0);
      s += "<text x=\"" + Num((a + b) / 2) + "\" y=\"" + Num(strip_top + 15) +
           "\" text-anchor=\"middle\" font-size=\"" + Num(size) + "\">" +
           analysis::plot::Escape(l.text) + "</text>";
    }
  }
}

/// Every series (a polyline per run of finite values) and, for several, the legend.
void AppendSeries(const TimePlot& plot, const PlotFrame& f, std::string& s) {
  double legend_x = f.left;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& series = plot.series[k];
    const std::string colour = kColours[k % kColours.size()];
    const std::string dash = kDashes[k % kDashes.size()];
    const std::string style = "fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.6\"" +
                              (dash.empty() ? "" : " stroke-dasharray=\"" + dash + "\"");
    std::string points;
    auto flush = [&] {
      if (!points.empty())
        s += "<polyline class=\"series\" points=\"" + points + "\" " + style + "/>";
      points.clear();
    };
    for (std::size_t i = 0; i < series.time_s.size(); ++i) {
      if (!std::isfinite(series.values[i])) {
        flush();
        continue;
      }
      points += (points.empty() ? "" : " ") + Num(f.X(series.time_s[i])) + "," +
                Num(f.Y(series.values[i]));
    }
    flush();
    if (f.legend_rows > 0) {
      s += "<line x1=\"" + Num(legend_x) + "\" x2=\"" + Num(legend_x + 24) +
           "\" y1=\"34\" y2=\"34\" " + style + "/>";
      s += "<text x=\"" + Num(legend_x + 28) + "\" y=\"38\" font-size=\"12\">" +
           analysis::plot::Escape(series.name) + "</text>";
      legend_x += 40 + 7.2 * static_cast<double>(series.name.size());
    }
  }
}

}  // namespace

std::string RenderTimePlot(const TimePlot& plot) {
  const PlotFrame f = FrameOf(plot);
  std::string s = core::Format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" "
      "font-family=\"%s\"><rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>",
      plot.width, plot.height, plot.width, plot.height, kFont);
  s += "<text x=\"" + Num(plot.width / 2.0) +
       "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">" +
       analysis::plot::Escape(plot.title) + "</text>";
  AppendAxes(plot, f, s);
  AppendLabels(plot, f, s);
  AppendSeries(plot, f, s);
  return s + "</svg>";
}

}  // namespace plavis::tracker
