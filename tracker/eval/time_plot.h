#pragma once
// A time plot of descriptors with the phoneme labels under it (thesis fig. 4.3 and 4.10: lip
// width and opening against time over the labelled audio), as a standalone SVG in the style of
// analysis/plot.h (white background, sans-serif 12 px ticks, Okabe-Ito colours).

#include <string>
#include <vector>

namespace plavis::tracker {

struct TimeSeries {
  std::string name;
  std::vector<double> time_s;
  std::vector<double> values;  ///< same size as time_s; non-finite values break the line
};

struct LabelledInterval {
  double start_s = 0, end_s = 0;
  std::string text;  ///< empty for silence
};

struct TimePlot {
  std::string title;
  std::string y_label;                   ///< with its unit
  std::vector<TimeSeries> series;        ///< the first is drawn in black (the reference)
  std::vector<LabelledInterval> labels;  ///< drawn as a strip under the time axis
  int width = 760, height = 280;
};

/// Layout (px, y down): plot area x from 64 to width − 16, y from 40 + 18 per legend row to
/// height − 48 − (28 with labels); time runs over the data's span. Each series is a polyline
/// (class "series"); with labels, a strip of boxes (class "label") under the axis title, one per
/// labelled interval, and dotted boundaries across the plot area. Throws core::InputError when
/// a series' time and values differ in length.
std::string RenderTimePlot(const TimePlot& plot);

}  // namespace plavis::tracker
