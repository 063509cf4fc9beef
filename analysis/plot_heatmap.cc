// RenderHeatmap (plot.h): a confusion matrix as coloured cells with their values.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "analysis/plot.h"
#include "analysis/plot_axes.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis::plot {
namespace {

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

void CheckHeatmap(const Heatmap& heatmap) {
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
}

/// The figure's geometry in px: cells of `cell` px from (left, top) to (left + grid_w,
/// bottom), row labels to their left, column labels below (turned when wider than a cell).
struct HeatmapLayout {
  double cell = 0;
  double row_label_width = 0, column_label_width = 0;
  bool rotate_columns = false;
  double grid_w = 0, grid_h = 0;
  double width = 0, height = 0;
  double left = 0, top = 0, bottom = 0;
  double labels_end = 0;  ///< below the column labels
};

HeatmapLayout LayoutHeatmap(const Heatmap& heatmap) {
  const Eigen::Index n = heatmap.values.rows(), m = heatmap.values.cols();
  HeatmapLayout l;
  l.cell = heatmap.cell;
  l.row_label_width = WidestLabel(heatmap.row_labels, kTickSize);
  l.column_label_width = WidestLabel(heatmap.column_labels, kTickSize);
  l.rotate_columns = l.column_label_width > l.cell - 4;
  l.grid_w = l.cell * static_cast<double>(m);
  l.grid_h = l.cell * static_cast<double>(n);
  const double margin = std::max(48.0, 40 + l.row_label_width);
  l.width = std::max(margin + l.grid_w + kRight, TextWidth(heatmap.title, kTitleSize) + 24);
  // Under a title wider than the matrix, the matrix and its labels are centred.
  l.left = margin + (l.width - (margin + l.grid_w + kRight)) / 2;
  l.top = kTop;
  l.bottom = l.top + l.grid_h;
  l.labels_end = l.rotate_columns ? l.bottom + 6 + l.column_label_width : l.bottom + 19;
  l.height = l.labels_end + (heatmap.column_axis.empty() ? 10 : 30);
  return l;
}

/// Colour scale: each value over the largest of its row (or of the matrix).
Eigen::VectorXd ColourScales(const Heatmap& heatmap) {
  const Eigen::Index n = heatmap.values.rows(), m = heatmap.values.cols();
  Eigen::VectorXd scale(n);
  const double global = n * m > 0 ? heatmap.values.maxCoeff() : 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    scale(i) = heatmap.row_normalised && m > 0 ? heatmap.values.row(i).maxCoeff() : global;
  }
  return scale;
}

/// Every cell with its hover title, and its value on the non-zero ones.
void DrawCells(Svg& svg, const Heatmap& heatmap, const HeatmapLayout& l) {
  const Eigen::Index n = heatmap.values.rows(), m = heatmap.values.cols();
  const Eigen::VectorXd scale = ColourScales(heatmap);
  const double cell = l.cell, left = l.left, top = l.top;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      const double v = heatmap.values(i, j);
      const double t = std::isfinite(v) && scale(i) > 0 ? v / scale(i) : 0;
      const auto rgb = BlueScale(t);
      const double x = left + cell * static_cast<double>(j);
      const double y = top + cell * static_cast<double>(i);
      const std::string value = std::isfinite(v) ? Label(v, heatmap.decimals) : "NA";
      svg.Raw("<rect class=\"cell\" x=\"" + SvgNumber(x) + "\" y=\"" + SvgNumber(y) +
              "\" width=\"" + SvgNumber(cell) + "\" height=\"" + SvgNumber(cell) + "\" fill=\"" +
              Hex(rgb) + "\" stroke=\"#d9d9d9\" stroke-width=\"0.5\"><title>" +
              Escape(heatmap.row_labels[i] + " \u2192 " + heatmap.column_labels[j] + ": " + value) +
              "</title></rect>\n");
      if (v == 0) continue;
      const double size = FitSize(value, cell - 4, kTickSize);
      const char* ink = Luminance(rgb) < 0.3 ? "#ffffff" : "#000000";
      svg.Text(x + cell / 2, y + cell / 2 + CentreToBaseline(size), value, size, "middle",
               std::string(" class=\"count\" fill=\"") + ink + "\"");
    }
  }
}

/// Correct responses: cells whose response label is the stimulus label.
void DrawCorrectCells(Svg& svg, const Heatmap& heatmap, const HeatmapLayout& l) {
  const Eigen::Index n = heatmap.values.rows(), m = heatmap.values.cols();
  const double cell = l.cell, left = l.left, top = l.top;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      if (heatmap.row_labels[i] != heatmap.column_labels[j]) continue;
      // A black ring with a white one inside shows on dark and on white cells alike.
      const double x = left + cell * static_cast<double>(j),
                   y = top + cell * static_cast<double>(i);
      svg.Raw("<rect class=\"diagonal\" x=\"" + SvgNumber(x + 1) + "\" y=\"" + SvgNumber(y + 1) +
              "\" width=\"" + SvgNumber(cell - 2) + "\" height=\"" + SvgNumber(cell - 2) +
              "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"2\"/>\n");
      svg.Raw("<rect x=\"" + SvgNumber(x + 2.5) + "\" y=\"" + SvgNumber(y + 2.5) + "\" width=\"" +
              SvgNumber(cell - 5) + "\" height=\"" + SvgNumber(cell - 5) +
              "\" fill=\"none\" stroke=\"#ffffff\" stroke-width=\"1\"/>\n");
    }
  }
}

void DrawHeatmapLabels(Svg& svg, const Heatmap& heatmap, const HeatmapLayout& l) {
  const Eigen::Index n = heatmap.values.rows(), m = heatmap.values.cols();
  const double cell = l.cell, left = l.left, top = l.top, bottom = l.bottom;
  for (Eigen::Index i = 0; i < n; ++i) {
    svg.Text(left - 6, top + cell * (i + 0.5) + CentreToBaseline(kTickSize), heatmap.row_labels[i],
             kTickSize, "end");
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    const double x = left + cell * (j + 0.5);
    if (l.rotate_columns) {
      svg.RotatedText(x + CentreToBaseline(kTickSize), bottom + 6, -90, heatmap.column_labels[j],
                      kTickSize, "end");
    } else {
      svg.Text(x, bottom + 19, heatmap.column_labels[j], kTickSize, "middle");
    }
  }
  if (!heatmap.row_axis.empty()) {
    svg.RotatedText(left - 14 - l.row_label_width, top + l.grid_h / 2, -90, heatmap.row_axis,
                    FitSize(heatmap.row_axis, l.grid_h + 20, kLabelSize), "middle");
  }
  if (!heatmap.column_axis.empty()) {
    svg.Text(left + l.grid_w / 2, l.labels_end + 20, heatmap.column_axis,
             FitSize(heatmap.column_axis, l.grid_w + 40, kLabelSize), "middle");
  }
}

}  // namespace

std::string RenderHeatmap(const Heatmap& heatmap) {
  CheckHeatmap(heatmap);
  const HeatmapLayout l = LayoutHeatmap(heatmap);
  Svg svg(l.width, l.height, heatmap.title);
  svg.Title(l.width / 2, heatmap.title, l.width - 16);
  DrawCells(svg, heatmap, l);
  DrawCorrectCells(svg, heatmap, l);
  svg.Raw("<rect x=\"" + SvgNumber(l.left) + "\" y=\"" + SvgNumber(l.top) + "\" width=\"" +
          SvgNumber(l.grid_w) + "\" height=\"" + SvgNumber(l.grid_h) +
          "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"/>\n");
  DrawHeatmapLabels(svg, heatmap, l);
  return svg.Finish();
}

}  // namespace plavis::analysis::plot
