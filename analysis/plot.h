#pragma once
// Publication-style figures as standalone inline SVG (no dependency): labelled axes with units,
// legends, error bars, heatmaps with values, dendrograms. Every function returns one <svg>
// element that can be embedded in HTML as it is or saved as a .svg file.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "analysis/hclust.h"

namespace plavis::analysis::plot {

/// One curve of a line plot; missing points (nullopt) break the line. `low`/`high` (same size
/// as x, or empty) draw vertical error bars.
struct Series {
  std::string name;
  std::vector<double> x;
  std::vector<std::optional<double>> y;
  std::vector<std::optional<double>> low, high;
};

struct LinePlot {
  std::string title;
  std::string x_label;  ///< with its unit, e.g. "SNR (dB)"
  std::string y_label;  ///< with its unit, e.g. "identification rate (%)"
  std::vector<Series> series;
  std::optional<double> y_min, y_max;  ///< default: from the data, with a margin
  std::vector<double> x_ticks;         ///< default: the union of the series' x
  int width = 520, height = 340;
};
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
std::string RenderHeatmap(const Heatmap& heatmap);

struct DendrogramPlot {
  std::string title;
  std::string y_label = "dissimilarity";
  Dendrogram tree;
  std::optional<double> cut_height;  ///< a dashed line and the classes it gives
  int width = 420, height = 300;
};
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
std::string RenderDotPlot(const DotPlot& plot);

/// Escapes &, <, >, " for SVG/HTML text.
std::string Escape(const std::string& text);

}  // namespace plavis::analysis::plot
