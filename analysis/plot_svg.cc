#include "analysis/plot_svg.h"

#include <algorithm>
#include <cmath>

#include "analysis/plot.h"
#include "core/text.h"

namespace plavis::analysis::plot {
namespace {

std::size_t CodePoints(const std::string& text) {
  return static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

}  // namespace

const char* Colour(std::size_t series) { return kPalette[series % kPalette.size()]; }

std::string SvgNumber(double v) {
  std::string s = core::Format("%.2f", v);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string Label(double v, int decimals) {
  std::string s = core::Format("%.*f", decimals, v);
  if (!s.empty() && s[0] == '-') {
    if (s.find_first_not_of("-0.") == std::string::npos) return s.substr(1);
    return "\u2212" + s.substr(1);
  }
  return s;
}

std::string CompactLabel(double v) {
  std::string s = core::Format("%.4g", v);
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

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

double TextWidth(const std::string& text, double size) {
  return static_cast<double>(CodePoints(text)) * kCharEm * size;
}

double WidestLabel(const std::vector<std::string>& labels, double size) {
  double widest = 0;
  for (const auto& label : labels) widest = std::max(widest, TextWidth(label, size));
  return widest;
}

double FitSize(const std::string& text, double width, double size) {
  const double natural = TextWidth(text, size);
  if (natural <= width || natural == 0) return size;
  return std::max(8.0, size * width / natural);
}

Svg::Svg(double width, double height, const std::string& title) {
  const std::string w = SvgNumber(std::ceil(width)), h = SvgNumber(std::ceil(height));
  out_ = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h +
         "\" viewBox=\"0 0 " + w + " " + h + "\" font-family=\"" + kFontFamily +
         "\" role=\"img\">\n";
  if (!title.empty()) out_ += "<title>" + Escape(title) + "</title>\n";
  out_ += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
}

void Svg::Text(double x, double y, const std::string& text, double size, const char* anchor,
               const std::string& attributes) {
  out_ += "<text x=\"" + SvgNumber(x) + "\" y=\"" + SvgNumber(y) + "\" font-size=\"" +
          SvgNumber(size) + "\" text-anchor=\"" + anchor + "\"" + attributes + ">" + Escape(text) +
          "</text>\n";
}

void Svg::RotatedText(double x, double y, double degrees, const std::string& text, double size,
                      const char* anchor) {
  Text(x, y, text, size, anchor,
       " transform=\"rotate(" + SvgNumber(degrees) + " " + SvgNumber(x) + " " + SvgNumber(y) +
           ")\"");
}

void Svg::Title(double centre_x, const std::string& title, double width) {
  if (title.empty()) return;
  Text(centre_x, 22, title, FitSize(title, width, kTitleSize), "middle", " font-weight=\"bold\"");
}

void Svg::Line(double x1, double y1, double x2, double y2, const char* stroke, double width,
               const std::string& attributes) {
  out_ += "<line x1=\"" + SvgNumber(x1) + "\" y1=\"" + SvgNumber(y1) + "\" x2=\"" + SvgNumber(x2) +
          "\" y2=\"" + SvgNumber(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" +
          SvgNumber(width) + "\"" + attributes + "/>\n";
}

void Svg::Marker(double x, double y, int shape, const char* fill, double r) {
  const std::string style =
      std::string(" fill=\"") + fill + "\" stroke=\"#ffffff\" stroke-width=\"0.8\"/>\n";
  auto point = [&](double dx, double dy) { return SvgNumber(x + dx) + "," + SvgNumber(y + dy); };
  std::string d;
  switch (shape % kShapes) {
    case 0:
      out_ += "<circle class=\"marker\" cx=\"" + SvgNumber(x) + "\" cy=\"" + SvgNumber(y) +
              "\" r=\"" + SvgNumber(r) + "\"" + style;
      return;
    case 1: {
      const double s = 0.9 * r;
      d = "M" + point(-s, -s) + "H" + SvgNumber(x + s) + "V" + SvgNumber(y + s) + "H" +
          SvgNumber(x - s) + "Z";
      break;
    }
    case 2: {
      const double s = 1.3 * r;
      d = "M" + point(0, -s) + "L" + point(0.866 * s, 0.5 * s) + "L" + point(-0.866 * s, 0.5 * s) +
          "Z";
      break;
    }
    case 3: {
      const double s = 1.25 * r;
      d = "M" + point(0, -s) + "L" + point(s, 0) + "L" + point(0, s) + "L" + point(-s, 0) + "Z";
      break;
    }
    case 4: {
      const double s = 1.3 * r;
      d = "M" + point(0, s) + "L" + point(0.866 * s, -0.5 * s) + "L" + point(-0.866 * s, -0.5 * s) +
          "Z";
      break;
    }
    default: {
      const double a = 1.25 * r, b = 0.42 * r;
      d = "M" + point(-b, -a) + "H" + SvgNumber(x + b) + "V" + SvgNumber(y - b) + "H" +
          SvgNumber(x + a) + "V" + SvgNumber(y + b) + "H" + SvgNumber(x + b) + "V" +
          SvgNumber(y + a) + "H" + SvgNumber(x - b) + "V" + SvgNumber(y + b) + "H" +
          SvgNumber(x - a) + "V" + SvgNumber(y - b) + "H" + SvgNumber(x - b) + "Z";
      break;
    }
  }
  out_ += "<path class=\"marker\" d=\"" + d + "\"" + style;
}

std::string ReportStyle(int max_width_px) {
  return "\nbody{font-family:\"DejaVu Sans\",Helvetica,Arial,sans-serif;margin:2em "
         "auto;max-width:" +
         std::to_string(max_width_px) +
         "px;color:#111;padding:0 1em}\n"
         "h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.25em;margin-top:2em;border-bottom:"
         "1px "
         "solid #ccc;padding-bottom:.2em}\n"
         "table{border-collapse:collapse;margin:.8em 0;font-size:.9em}th,td{border-bottom:1px "
         "solid "
         "#ddd;padding:.25em .6em;text-align:right}\n"
         "th{background:#f4f4f4}td:first-child,th:first-child{text-align:left}";
}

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

}  // namespace plavis::analysis::plot
