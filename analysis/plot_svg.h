#pragma once
// The drawing layer of the figures (internal to the plot_*.cc files): the house style (text
// sizes, font, palette, marker shapes), numbers and text as SVG prints and lays them out, and
// the builder of one <svg> element.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace plavis::analysis::plot {

// Text sizes (px). 12 px tick labels stay legible when the HTML report is printed.
inline constexpr double kTitleSize = 14;
inline constexpr double kLabelSize = 13;
inline constexpr double kTickSize = 12;
// Average advance of a sans-serif glyph in em: Helvetica is about 0.55, DejaVu Sans about 0.6;
// laying out with the wider value keeps labels apart whichever font the viewer has.
inline constexpr double kCharEm = 0.6;
inline constexpr double kTickLength = 5;
inline constexpr double kMarkerRadius = 4.2;
inline constexpr const char* kFontFamily = "Helvetica, Arial, 'DejaVu Sans', sans-serif";

// Okabe & Ito (2008) colour-blind-safe palette, without its yellow (too pale on white).
inline constexpr std::array<const char*, 7> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                        "#E69F00", "#56B4E9", "#000000"};
inline constexpr int kShapes = 6;  // circle, square, triangle, diamond, inverted triangle, plus

/// The colour of series `series` (the palette, cycled).
const char* Colour(std::size_t series);

/// A coordinate or size in SVG: at most 2 decimals, trailing zeros removed ("-0" → "0").
std::string SvgNumber(double v);
/// A number as printed on a figure, with a typographic minus sign (U+2212).
std::string Label(double v, int decimals);
/// Up to 4 significant digits, for values printed on their own (a cut height).
std::string CompactLabel(double v);
/// Fewest decimals (≤ 4) that print every value exactly.
int DecimalsFor(const std::vector<double>& values);

/// Width of `text` at font `size` px: kCharEm × size per code point.
double TextWidth(const std::string& text, double size);
/// The widest of `labels` at font `size`.
double WidestLabel(const std::vector<std::string>& labels, double size);
/// The font size (≤ `size`, ≥ 8) at which `text` fits in `width` px.
double FitSize(const std::string& text, double width, double size);
/// Offset from a line of text's vertical centre to its baseline.
inline double CentreToBaseline(double size) { return 0.35 * size; }

/// Accumulates the elements of one <svg>: a white background, then elements in drawing order.
class Svg {
 public:
  /// Opens the element (size rounded up to whole px), with `title` as its <title> if not empty.
  Svg(double width, double height, const std::string& title);

  void Text(double x, double y, const std::string& text, double size, const char* anchor,
            const std::string& attributes = {});
  /// Text turned by `degrees` (negative = anticlockwise) about its anchor (x, y).
  void RotatedText(double x, double y, double degrees, const std::string& text, double size,
                   const char* anchor);
  /// The figure's title, bold, centred at y = 22 and shrunk to fit `width`.
  void Title(double centre_x, const std::string& title, double width);
  void Line(double x1, double y1, double x2, double y2, const char* stroke, double width,
            const std::string& attributes = {});
  void Raw(const std::string& element) { out_ += element; }
  /// Marker of `shape` (0..kShapes-1) centred at (x, y), of about the area of a disc of
  /// radius r; a thin white outline keeps overlapping markers apart.
  void Marker(double x, double y, int shape, const char* fill, double r = kMarkerRadius);
  /// The whole element, closed.
  std::string Finish() { return out_ + "</svg>\n"; }

 private:
  std::string out_;
};

}  // namespace plavis::analysis::plot
