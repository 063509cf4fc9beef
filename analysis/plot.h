#pragma once
// Publication-style figures as standalone inline SVG (no dependency): labelled axes with units,
// legends, error bars, heatmaps with values, dendrograms. Every function returns one <svg>
// element that can be embedded in HTML as it is or saved as a .svg file. One file per chart
// kind (plot_line.cc, plot_heatmap.cc, plot_dendrogram.cc, plot_dot.cc, plot_box.cc,
// plot_scatter.cc) over the layout of the axes (plot_axes.h) and the SVG builder (plot_svg.h).
//
// Common conventions: white background, sans-serif text (ticks 12 px, axis titles 13 px, title
// 14 px bold), Okabe-Ito colours paired with distinct marker shapes (circle, square, triangle,
// diamond, inverted triangle, plus), tick labels with a typographic minus (U+2212). No element
// ids are used, so that several figures can share one HTML page. Layout of the axis figures
// (line and dot plots), in px with y downwards:
//  - plot area: x from 64 (or 40 + the widest y tick label, counting 7.2 px a character, when
//    wider) to width − 16; y from 40 + 20 × legend rows to height − 48 (more below rotated
//    category labels). A legend (two or more series) stands in centred rows under the title.
//  - inside the plot area the data ranges are widened by 4% of their span on each side (R's
//    xaxs = yaxs = "r"); y ticks fall at 1, 2 or 5 × 10^k.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "analysis/hclust.h"
#include "analysis/order_statistics.h"

namespace plavis::analysis::plot {

/// One curve of a line plot; missing points (nullopt) break the line. `low`/`high` (same size
/// as x, or empty) draw vertical error bars.
struct Series {
  std::string name;
  std::vector<double> x;
  std::vector<std::optional<double>> y;
  std::vector<std::optional<double>> low, high;
};

/// x range: from the first to the last x tick (or data x, whichever reaches further); y range:
/// [y_min, y_max] where given, otherwise the nice ticks enclosing the data and error bars. When
/// error bars are drawn, series k of S is shifted right by (k − (S−1)/2) × min(4, 12/(S−1)) px
/// so that bars at the same x stay apart; without error bars points sit exactly at their x.
/// Points are joined in the order given.
struct LinePlot {
  std::string title;
  std::string x_label;  ///< with its unit, e.g. "SNR (dB)"
  std::string y_label;  ///< with its unit, e.g. "identification rate (%)"
  std::vector<Series> series;
  std::optional<double> y_min, y_max;  ///< default: from the data, with a margin
  std::vector<double> x_ticks;         ///< default: the union of the series' x
  int width = 520, height = 340;
};
/// Throws core::InputError if a series' y, low or high does not match its x in length.
std::string RenderLinePlot(const LinePlot& plot);

struct Heatmap {
  std::string title;
  std::string row_axis;     ///< e.g. "stimulus"
  std::string column_axis;  ///< e.g. "response"
  std::vector<std::string> row_labels, column_labels;
  Eigen::MatrixXd values;      ///< colour by value / max of the row (row-normalised) or global
  bool row_normalised = true;  ///< colour scale per row (confusions) or global
  int decimals = 0;            ///< digits of the printed cell values
  int cell = 34;               ///< cell size in px
};
/// Cells run from white (0) to dark blue (the row's or the matrix's maximum); every non-zero cell
/// prints its value (white on dark cells); cells whose row and column labels are equal (correct
/// responses) are outlined. The figure's size follows from `cell` and the labels. Throws
/// core::InputError if the label counts do not match the matrix or `cell` < 8.
std::string RenderHeatmap(const Heatmap& heatmap);

struct DendrogramPlot {
  std::string title;
  std::string y_label = "dissimilarity";
  Dendrogram tree;
  std::optional<double> cut_height;  ///< a dashed line and the classes it gives
  int width = 420, height = 300;
};
/// Leaves stand at height 0 in `tree.order`, leaf k (0-based) centred in the k-th of n equal
/// slots across the plot area (x from 64, or wider y tick labels, to width − 16 − the cut
/// label); the height axis runs from 0 at y = height − 28 (higher under rotated long labels) up
/// to the first nice tick ≥ every height and the cut, at y = 40. Each merge is a U-shaped link
/// at its height, centred on the mean x of its two children. With a cut, the classes below it
/// (merges with height ≤ cut, as R's cutree(h)) are coloured and their number is printed.
/// Empty labels are numbered 1..n. Throws core::InputError for a tree whose merge, height and
/// order do not fit R's hclust convention.
std::string RenderDendrogram(const DendrogramPlot& plot);

/// Values per category for several series (e.g. Sumby-Pollack R_vc per participant for
/// natural and plf), drawn as dots with a dashed line at `reference` if set.
struct DotPlot {
  std::string title;
  std::string x_label, y_label;
  std::vector<std::string> categories;
  std::vector<std::string> series_names;
  std::vector<std::vector<std::optional<double>>> values;  ///< [series][category]
  std::optional<double> y_min, y_max;
  std::optional<double> reference;
  int width = 560, height = 320;
};
/// Category k of n is centred in the k-th of n equal bands of the plot area; several series are
/// set side by side (≤ 4 px apart) within a band. Category labels turn by 45° when they do not
/// fit their band. Throws core::InputError if `values` does not hold one value per category for
/// each named series.
std::string RenderDotPlot(const DotPlot& plot);

/// The box numbers and quantiles the figures use are the analysis's own (order_statistics.h);
/// these names keep the figures' callers (the tracker's and the study's reports) as they are.
using analysis::BoxStats;
using analysis::ComputeBoxStats;
using analysis::Quantile;

/// Distributions per category (e.g. RMS modelling error per viseme for the data and for the
/// residual, thesis fig. 1.6): one box per category.
struct BoxPlot {
  std::string title;
  std::string x_label, y_label;  ///< y with its unit, e.g. "RMS error (mm)"
  std::vector<std::string> categories;
  std::vector<std::vector<double>> values;  ///< [category] samples
  std::optional<double> y_min, y_max;       ///< default: nice ticks enclosing every value
  int width = 560, height = 320;
};
/// Layout as the dot plot (plot area and bands): category k of n is centred in the k-th of n
/// equal bands; its box (class "box") spans Q1..Q3 and is min(0.5 × band, 48) px wide, with the
/// median as a 2 px line (class "median") across it, whiskers (class "whisker") from the box to
/// whisker_low and whisker_high with caps half the box wide, and outliers as hollow circles
/// (class "outlier"). Categories without a finite value get no box. Each box carries a <title>
/// with n, the quartiles and the whiskers. Throws core::InputError if `values` does not hold one
/// sample per category.
std::string RenderBoxPlot(const BoxPlot& plot);

/// Points in a numeric plane (e.g. the visemes projected on a factorial plane, thesis fig. 1.7).
struct ScatterPlot {
  std::string title;
  std::string x_label, y_label;
  std::vector<double> x, y;
  std::vector<std::string> labels;  ///< empty, or one per point: drawn to its upper right
  std::vector<std::string> groups;  ///< empty, or one per point: colour, marker and legend
  bool zero_lines = false;          ///< dashed lines at x = 0 and y = 0 (when in range)
  std::optional<double> x_min, x_max, y_min, y_max;
  int width = 460, height = 420;
};
/// Axis figure layout (see the top of this file): both axes take nice ticks enclosing the data
/// (or the given bounds), widened by 4 % on each side; light grid lines at both axes' ticks.
/// Point i is a marker (class "marker") at (X(x_i), Y(y_i)); its label (class "point-label",
/// 10 px) starts at (X + 5, Y − 4). Groups are coloured and shaped in order of first
/// appearance, with a legend when there are two or more. Non-finite points are skipped. Throws
/// core::InputError if y, labels or groups do not match x in length.
std::string RenderScatterPlot(const ScatterPlot& plot);

/// Escapes &, <, >, " for SVG/HTML text, and drops the control characters XML 1.0 forbids
/// (all below U+0020 but tab, LF and CR).
std::string Escape(const std::string& text);

/// The style sheet the HTML reports share (analysis, tracking evaluation, tracking studies):
/// body, headings and tables, the body at most `max_width_px` wide; a page adds its own rules.
std::string ReportStyle(int max_width_px);

}  // namespace plavis::analysis::plot
