#include "tracker/model/preview.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {
namespace {

// ---------------------------------------------------------------------------------------------
// A 5 × 7 bitmap font (cap height 7 rows, 2 more rows for descenders), drawn at integer scales.
// Made for this file; ASCII 32-126 plus the few symbols figures need (± σ − × ° α).

constexpr int kGlyphWidth = 5;
constexpr int kGlyphRows = 9;
constexpr int kAdvance = 6;  // glyph width + 1 column of spacing, at scale 1

struct Glyph {
  char32_t code;
  const char* rows[kGlyphRows];  // '#' = ink; rows left null are empty
};

// clang-format off
constexpr Glyph kGlyphs[] = {
    {U' ', {}},
    {U'!', {"..#..", "..#..", "..#..", "..#..", "..#..", ".....", "..#.."}},
    {U'"', {".#.#.", ".#.#.", ".#.#."}},
    {U'#', {".#.#.", ".#.#.", "#####", ".#.#.", "#####", ".#.#.", ".#.#."}},
    {U'$', {"..#..", ".####", "#.#..", ".###.", "..#.#", "####.", "..#.."}},
    {U'%', {"##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##"}},
    {U'&', {".##..", "#..#.", "#.#..", ".#...", "#.#.#", "#..#.", ".##.#"}},
    {U'\'', {"..#..", "..#..", "....."}},
    {U'(', {"...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."}},
    {U')', {".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."}},
    {U'*', {".....", "..#..", "#.#.#", ".###.", "#.#.#", "..#..", "....."}},
    {U'+', {".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."}},
    {U',', {".....", ".....", ".....", ".....", ".....", "..#..", "..#..", ".#..."}},
    {U'-', {".....", ".....", ".....", "#####", ".....", ".....", "....."}},
    {U'.', {".....", ".....", ".....", ".....", ".....", ".....", "..#.."}},
    {U'/', {".....", "....#", "...#.", "..#..", ".#...", "#....", "....."}},
    {U'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."}},
    {U'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {U'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"}},
    {U'3', {"#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."}},
    {U'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."}},
    {U'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###."}},
    {U'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."}},
    {U'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."}},
    {U'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."}},
    {U'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."}},
    {U':', {".....", ".....", "..#..", ".....", ".....", "..#..", "....."}},
    {U';', {".....", ".....", "..#..", ".....", ".....", "..#..", "..#..", ".#..."}},
    {U'<', {"...#.", "..#..", ".#...", "#....", ".#...", "..#..", "...#."}},
    {U'=', {".....", ".....", "#####", ".....", "#####", ".....", "....."}},
    {U'>', {".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#..."}},
    {U'?', {".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#.."}},
    {U'@', {".###.", "#...#", "....#", ".##.#", "#.#.#", "#.#.#", ".###."}},
    {U'A', {".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
    {U'B', {"####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."}},
    {U'C', {".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."}},
    {U'D', {"###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."}},
    {U'E', {"#####", "#....", "#....", "####.", "#....", "#....", "#####"}},
    {U'F', {"#####", "#....", "#....", "####.", "#....", "#....", "#...."}},
    {U'G', {".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"}},
    {U'H', {"#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
    {U'I', {".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {U'J', {"..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
    {U'K', {"#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"}},
    {U'L', {"#....", "#....", "#....", "#....", "#....", "#....", "#####"}},
    {U'M', {"#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"}},
    {U'N', {"#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"}},
    {U'O', {".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
    {U'P', {"####.", "#...#", "#...#", "####.", "#....", "#....", "#...."}},
    {U'Q', {".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"}},
    {U'R', {"####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"}},
    {U'S', {".####", "#....", "#....", ".###.", "....#", "....#", "####."}},
    {U'T', {"#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
    {U'U', {"#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
    {U'V', {"#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
    {U'W', {"#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."}},
    {U'X', {"#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"}},
    {U'Y', {"#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."}},
    {U'Z', {"#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"}},
    {U'[', {".###.", ".#...", ".#...", ".#...", ".#...", ".#...", ".###."}},
    {U'\\', {".....", "#....", ".#...", "..#..", "...#.", "....#", "....."}},
    {U']', {".###.", "...#.", "...#.", "...#.", "...#.", "...#.", ".###."}},
    {U'^', {"..#..", ".#.#.", "#...#"}},
    {U'_', {".....", ".....", ".....", ".....", ".....", ".....", ".....", "#####"}},
    {U'`', {".#...", "..#.."}},
    {U'a', {".....", ".....", ".###.", "....#", ".####", "#...#", ".####"}},
    {U'b', {"#....", "#....", "####.", "#...#", "#...#", "#...#", "####."}},
    {U'c', {".....", ".....", ".###.", "#....", "#....", "#...#", ".###."}},
    {U'd', {"....#", "....#", ".####", "#...#", "#...#", "#...#", ".####"}},
    {U'e', {".....", ".....", ".###.", "#...#", "#####", "#....", ".###."}},
    {U'f', {"..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#..."}},
    {U'g', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
    {U'h', {"#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#"}},
    {U'i', {"..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###."}},
    {U'j', {"...#.", ".....", "..##.", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
    {U'k', {"#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#."}},
    {U'l', {".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {U'm', {".....", ".....", "##.#.", "#.#.#", "#.#.#", "#.#.#", "#.#.#"}},
    {U'n', {".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#"}},
    {U'o', {".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###."}},
    {U'p', {".....", ".....", "####.", "#...#", "#...#", "#...#", "####.", "#....", "#...."}},
    {U'q', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", "....#"}},
    {U'r', {".....", ".....", "#.##.", "##..#", "#....", "#....", "#...."}},
    {U's', {".....", ".....", ".####", "#....", ".###.", "....#", "####."}},
    {U't', {".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##."}},
    {U'u', {".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#"}},
    {U'v', {".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
    {U'w', {".....", ".....", "#...#", "#...#", "#.#.#", "#.#.#", ".#.#."}},
    {U'x', {".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#"}},
    {U'y', {".....", ".....", "#...#", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
    {U'z', {".....", ".....", "#####", "...#.", "..#..", ".#...", "#####"}},
    {U'{', {"...#.", "..#..", "..#..", ".#...", "..#..", "..#..", "...#."}},
    {U'|', {"..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
    {U'}', {".#...", "..#..", "..#..", "...#.", "..#..", "..#..", ".#..."}},
    {U'~', {".....", ".....", ".#...", "#.#.#", "...#."}},
    {U'\u00b1', {"..#..", "..#..", "#####", "..#..", "..#..", ".....", "#####"}},  // ±
    {U'\u03c3', {".....", ".....", ".####", "#..#.", "#...#", "#...#", ".###."}},  // σ
    {U'\u2212', {".....", ".....", ".....", "#####", ".....", ".....", "....."}},  // −
    {U'\u00d7', {".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "....."}},  // ×
    {U'\u00b0', {".##..", "#..#.", "#..#.", ".##.."}},                             // °
    {U'\u03b1', {".....", ".....", ".##.#", "#..#.", "#..#.", "#..#.", ".##.#"}},  // α
};
constexpr Glyph kMissingGlyph = {
    0, {"#####", "#...#", "#...#", "#...#", "#...#", "#...#", "#####"}};
// clang-format on

const Glyph& GlyphFor(char32_t code) {
  for (const auto& g : kGlyphs) {
    if (g.code == code) return g;
  }
  return kMissingGlyph;
}

/// UTF-8 → code points (an invalid byte becomes U+FFFD, drawn as the missing-glyph box).
std::u32string Decode(std::string_view text) {
  std::u32string out;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const int extra = c < 0x80           ? 0
                      : (c >> 5) == 0x6  ? 1
                      : (c >> 4) == 0xE  ? 2
                      : (c >> 3) == 0x1E ? 3
                                         : -1;
    if (extra < 0 || (extra > 0 && i + static_cast<std::size_t>(extra) >= text.size())) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    char32_t code = extra == 0 ? c : c & (0x3F >> extra);
    bool valid = true;
    for (int k = 1; k <= extra; ++k) {
      const auto cc = static_cast<unsigned char>(text[i + k]);
      valid = valid && (cc >> 6) == 0x2;
      code = (code << 6) | (cc & 0x3F);
    }
    out.push_back(valid ? code : 0xFFFD);
    i += valid ? static_cast<std::size_t>(extra) + 1 : 1;
  }
  return out;
}

int TextWidth(std::string_view text, int scale) {
  const auto n = static_cast<int>(Decode(text).size());
  return n == 0 ? 0 : (n * kAdvance - 1) * scale;
}

constexpr int TextHeight(int scale) { return 7 * scale; }  // cap height; descenders below

// ---------------------------------------------------------------------------------------------
// Drawing: shapes accumulate a coverage mask (maximum, so that a dot on a line does not darken
// it), then the mask is blended onto the image in one colour.

struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0, x1) × [y0, y1)
};

core::Rgb Blend(core::Rgb under, core::Rgb over, double alpha) {
  auto mix = [&](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + (b - a) * alpha));
  };
  return {mix(under.r, over.r), mix(under.g, over.g), mix(under.b, over.b)};
}

class Canvas {
 public:
  explicit Canvas(core::Image& image)
      : image_(image), mask_(static_cast<std::size_t>(image.width) * image.height, 0.0f) {}

  void Clip(const Rect& clip) {
    clip_ = {std::max(0, clip.x0), std::max(0, clip.y0), std::min(image_.width, clip.x1),
             std::min(image_.height, clip.y1)};
  }

  /// A disc of radius r px centred at (u, v) (continuous coordinates: pixel (i, j) spans
  /// [i, i + 1) × [j, j + 1)), its edge anti-aliased over one pixel.
  void Dot(double u, double v, double r) {
    if (!std::isfinite(u) || !std::isfinite(v)) return;
    const Rect box = Bounds(u - r - 1, v - r - 1, u + r + 1, v + r + 1);
    for (int y = box.y0; y < box.y1; ++y) {
      for (int x = box.x0; x < box.x1; ++x) {
        const double d = std::hypot(x + 0.5 - u, y + 0.5 - v);
        Cover(x, y, r + 0.5 - d);
      }
    }
  }

  /// A segment of the given width with round ends, anti-aliased.
  void Line(double u1, double v1, double u2, double v2, double width) {
    if (!std::isfinite(u1) || !std::isfinite(v1) || !std::isfinite(u2) || !std::isfinite(v2)) {
      return;
    }
    const double h = width / 2;
    const Rect box = Bounds(std::min(u1, u2) - h - 1, std::min(v1, v2) - h - 1,
                            std::max(u1, u2) + h + 1, std::max(v1, v2) + h + 1);
    const double dx = u2 - u1, dy = v2 - v1, length2 = dx * dx + dy * dy;
    for (int y = box.y0; y < box.y1; ++y) {
      for (int x = box.x0; x < box.x1; ++x) {
        const double px = x + 0.5 - u1, py = y + 0.5 - v1;
        const double t = length2 > 0 ? std::clamp((px * dx + py * dy) / length2, 0.0, 1.0) : 0;
        Cover(x, y, h + 0.5 - std::hypot(px - t * dx, py - t * dy));
      }
    }
  }

  /// Fills pixels whose centre lies in [u0, u1) × [v0, v1) (axis-aligned rules and bars).
  void Fill(double u0, double v0, double u1, double v1) {
    const Rect box = Bounds(u0, v0, u1, v1);
    for (int y = box.y0; y < box.y1; ++y) {
      for (int x = box.x0; x < box.x1; ++x) Cover(x, y, 1);
    }
  }

  /// Text at integer scale with its top-left corner at (x, y) px.
  void Text(int x, int y, std::string_view text, int scale) {
    int pen = x;
    for (const char32_t code : Decode(text)) {
      const Glyph& g = GlyphFor(code);
      for (int row = 0; row < kGlyphRows; ++row) {
        if (g.rows[row] == nullptr) continue;
        for (int col = 0; col < kGlyphWidth && g.rows[row][col] != '\0'; ++col) {
          if (g.rows[row][col] != '#') continue;
          Fill(pen + col * scale, y + row * scale, pen + (col + 1) * scale, y + (row + 1) * scale);
        }
      }
      pen += kAdvance * scale;
    }
  }

  /// Blends the accumulated mask onto the image in `colour` and clears it.
  void Paint(core::Rgb colour) {
    for (int y = touched_.y0; y < touched_.y1; ++y) {
      for (int x = touched_.x0; x < touched_.x1; ++x) {
        float& m = mask_[Index(x, y)];
        if (m > 0) image_.at(x, y) = Blend(image_.at(x, y), colour, m);
        m = 0;
      }
    }
    touched_ = {image_.width, image_.height, 0, 0};
  }

 private:
  std::size_t Index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(image_.width) + x;
  }
  Rect Bounds(double u0, double v0, double u1, double v1) {
    auto lo = [](double v, int limit) {
      return static_cast<int>(std::clamp(std::floor(v), static_cast<double>(limit), 1e7));
    };
    auto hi = [](double v, int limit) {
      return static_cast<int>(std::clamp(std::ceil(v), -1e7, static_cast<double>(limit)));
    };
    Rect r{lo(u0, clip_.x0), lo(v0, clip_.y0), hi(u1, clip_.x1), hi(v1, clip_.y1)};
    touched_ = {std::min(touched_.x0, r.x0), std::min(touched_.y0, r.y0),
                std::max(touched_.x1, r.x1), std::max(touched_.y1, r.y1)};
    return r;
  }
  void Cover(int x, int y, double coverage) {
    if (coverage <= 0) return;
    float& m = mask_[Index(x, y)];
    m = std::max(m, static_cast<float>(std::min(coverage, 1.0)));
  }

  core::Image& image_;
  std::vector<float> mask_;
  Rect clip_{0, 0, image_.width, image_.height};
  Rect touched_{image_.width, image_.height, 0, 0};
};

// ---------------------------------------------------------------------------------------------
// Layout (px). The views are side by side under the title band; each is centred on `centre`.

constexpr int kTitleScale = 2;
constexpr int kTitleBand = 36;  // when there is a title
constexpr int kViewTitleScale = 2;
constexpr int kNoteScale = 1;
constexpr double kDotRadius = 2.2;
constexpr double kContourWidth = 1.5;
constexpr core::Rgb kWhite = {255, 255, 255};
constexpr core::Rgb kInk = {34, 34, 34};
constexpr core::Rgb kFaint = {120, 120, 120};
constexpr core::Rgb kRule = {215, 215, 215};

/// Lip contour point indices ordered by their number: lip_outer_NN, lip_inner_NN.
std::vector<std::vector<int>> LipContours(const std::vector<ModelPoint>& points) {
  std::vector<std::vector<int>> contours;
  for (const std::string_view prefix : {"lip_outer_", "lip_inner_"}) {
    std::vector<std::pair<long long, int>> numbered;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string_view name = points[i].name;
      if (name.substr(0, prefix.size()) != prefix) continue;
      if (const auto n = core::ParseInt(name.substr(prefix.size())); n && *n >= 0) {
        numbered.emplace_back(*n, static_cast<int>(i));
      }
    }
    std::sort(numbered.begin(), numbered.end());
    std::vector<int> contour;
    for (const auto& [n, i] : numbered) contour.push_back(i);
    if (contour.size() >= 2) contours.push_back(std::move(contour));
  }
  return contours;
}

struct View {
  Rect area;
  int horizontal_axis;  // 0 = x (front), 2 = z (profile)
  double centre_h, centre_v;
  double mm_per_px;
  double U(const Eigen::Vector3d& p) const {
    return area.x0 + (area.x1 - area.x0) / 2.0 + (p(horizontal_axis) - centre_h) / mm_per_px;
  }
  double V(const Eigen::Vector3d& p) const {
    return area.y0 + (area.y1 - area.y0) / 2.0 - (p.y() - centre_v) / mm_per_px;
  }
};

/// Scale bar length: the longest of 5, 10, 20, 50, 100 mm within a quarter of the view.
double ScaleBarMm(double view_mm) {
  double best = 5;
  for (double mm : {5.0, 10.0, 20.0, 50.0, 100.0}) {
    if (mm <= view_mm / 4) best = mm;
  }
  return best;
}

void CheckOptions(const PreviewOptions& o) {
  if (o.view_width < 16 || o.view_height < 16 || o.view_width > 8192 || o.view_height > 8192) {
    throw core::InputError(core::Format("preview: view size %d x %d px is outside 16 .. 8192",
                                        o.view_width, o.view_height));
  }
  if (!(o.mm_per_px > 0) || !std::isfinite(o.mm_per_px)) {
    throw core::InputError("preview: mm_per_px must be a positive number");
  }
  if (o.centre_mm && !o.centre_mm->allFinite()) {
    throw core::InputError("preview: centre_mm must be finite");
  }
}

}  // namespace

namespace {

/// Framing: the given centre, else the middle of the bounding box of every finite point.
Eigen::Vector3d PreviewCentre(const std::vector<PreviewLayer>& layers,
                              const PreviewOptions& options) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  if (options.centre_mm) {
    centre = *options.centre_mm;
  } else {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& layer : layers) {
      for (Eigen::Index i = 0; i < layer.points.cols(); ++i) {
        if (!layer.points.col(i).allFinite()) continue;
        lo = lo.cwiseMin(layer.points.col(i));
        hi = hi.cwiseMax(layer.points.col(i));
      }
    }
    if ((lo.array() <= hi.array()).all()) centre = (lo + hi) / 2;
  }
  return centre;
}

/// Every layer in both views: its lip contours and its points, in its colour.
void DrawLayers(Canvas& canvas, const View (&views)[2], const std::vector<ModelPoint>& points,
                const std::vector<PreviewLayer>& layers) {
  const auto contours = LipContours(points);
  for (const auto& layer : layers) {
    for (const View& view : views) {
      canvas.Clip(view.area);
      for (const auto& contour : contours) {
        const std::size_t n = contour.size();
        for (std::size_t j = 0; j < n; ++j) {
          if (n == 2 && j == 1) break;  // two points: one segment, not a loop
          const Eigen::Vector3d a = layer.points.col(contour[j]);
          const Eigen::Vector3d b = layer.points.col(contour[(j + 1) % n]);
          canvas.Line(view.U(a), view.V(a), view.U(b), view.V(b), kContourWidth);
        }
      }
      for (Eigen::Index i = 0; i < layer.points.cols(); ++i) {
        const Eigen::Vector3d p = layer.points.col(i);
        canvas.Dot(view.U(p), view.V(p), kDotRadius);
      }
      canvas.Paint(layer.colour);
    }
  }
}

/// Each view's name, note and scale bar (bottom left, with end ticks and its length).
void DrawViewLabels(Canvas& canvas, const View (&views)[2], const PreviewOptions& options) {
  const int vw = options.view_width;
  const char* names[2] = {"front", "profile"};
  const char* notes[2] = {"viewer facing the speaker", "seen from the speaker's right"};
  const double bar_mm = ScaleBarMm(vw * options.mm_per_px);
  const double bar_px = bar_mm / options.mm_per_px;
  for (int k = 0; k < 2; ++k) {
    const Rect& a = views[k].area;
    canvas.Clip(a);
    const int name_w = TextWidth(names[k], kViewTitleScale);
    canvas.Text(a.x0 + (vw - name_w) / 2, a.y0 + 8, names[k], kViewTitleScale);
    canvas.Paint(kInk);
    const int note_w = TextWidth(notes[k], kNoteScale);
    canvas.Text(a.x0 + (vw - note_w) / 2, a.y0 + 8 + TextHeight(kViewTitleScale) + 6, notes[k],
                kNoteScale);
    const double x0 = a.x0 + 12, y = a.y1 - 14;
    canvas.Fill(x0, y, x0 + bar_px, y + 1);
    canvas.Fill(x0, y - 3, x0 + 1, y + 4);
    canvas.Fill(x0 + bar_px - 1, y - 3, x0 + bar_px, y + 4);
    const std::string bar_text = core::Format("%g mm", bar_mm);
    canvas.Text(static_cast<int>(x0 + bar_px) + 6, static_cast<int>(y) - 3, bar_text, kNoteScale);
    canvas.Paint(kFaint);
  }
}

}  // namespace

core::Image RenderPreview(const std::vector<ModelPoint>& points,
                          const std::vector<PreviewLayer>& layers, const std::string& title,
                          const PreviewOptions& options) {
  CheckOptions(options);
  for (std::size_t k = 0; k < layers.size(); ++k) {
    if (layers[k].points.cols() != static_cast<Eigen::Index>(points.size())) {
      throw core::InputError(core::Format("preview: layer %zu has %ld points for %zu model points",
                                          k + 1, static_cast<long>(layers[k].points.cols()),
                                          points.size()));
    }
  }
  const Eigen::Vector3d centre = PreviewCentre(layers, options);
  const int vw = options.view_width, vh = options.view_height;
  const int top = title.empty() ? 0 : kTitleBand;
  core::Image image(2 * vw, top + vh, kWhite);
  Canvas canvas(image);
  const View views[2] = {
      {{0, top, vw, top + vh}, 0, centre.x(), centre.y(), options.mm_per_px},
      {{vw, top, 2 * vw, top + vh}, 2, centre.z(), centre.y(), options.mm_per_px}};

  // Frame: a rule between the views.
  canvas.Fill(vw, top, vw + 1, top + vh);
  canvas.Paint(kRule);
  DrawLayers(canvas, views, points, layers);

  canvas.Clip({0, 0, image.width, image.height});
  if (!title.empty()) {
    const int w = TextWidth(title, kTitleScale);
    canvas.Text((image.width - w) / 2, (kTitleBand - TextHeight(kTitleScale)) / 2, title,
                kTitleScale);
    canvas.Paint(kInk);
  }
  if (options.labels) DrawViewLabels(canvas, views, options);
  return image;
}

core::Image RenderNomogram(const ShapeModel& model, const std::string& parameter, double sigma,
                           const PreviewOptions& options) {
  const auto& names = model.parameter_names();
  const auto it = std::find(names.begin(), names.end(), parameter);
  if (it == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw core::InputError("nomogram: unknown parameter '" + parameter +
                           "' (the model has: " + (known.empty() ? "none" : known) + ")");
  }
  if (!std::isfinite(sigma)) throw core::InputError("nomogram: sigma must be finite");
  const auto k = static_cast<Eigen::Index>(it - names.begin());
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(names.size()));
  const Eigen::Matrix3Xd neutral = model.SynthesizePoints(alpha);
  alpha(k) = -std::abs(sigma);
  const Eigen::Matrix3Xd minus = model.SynthesizePoints(alpha);
  alpha(k) = std::abs(sigma);
  const Eigen::Matrix3Xd plus = model.SynthesizePoints(alpha);

  // Every nomogram of a model is framed on its mean posture, so that a series lines up.
  PreviewOptions framed = options;
  const Eigen::Vector3d lo = neutral.rowwise().minCoeff(), hi = neutral.rowwise().maxCoeff();
  if (!framed.centre_mm) framed.centre_mm = (lo + hi) / 2;
  if (framed.mm_per_px <= 0) {
    // Fit the mean posture with a margin (the title band and the scale bar take ~70 px).
    const Eigen::Vector3d span = hi - lo;
    const double width = std::max(span.x(), span.z()), height = span.y();
    framed.mm_per_px =
        1.15 * std::max(width / framed.view_width, height / (framed.view_height - 70.0));
  }
  const std::string s = core::Format("%g", std::abs(sigma));
  // −σ and +σ first, the neutral posture on top: points that do not move stay grey.
  const std::vector<PreviewLayer> layers = {
      {minus, kNomogramMinus}, {plus, kNomogramPlus}, {neutral, kNomogramNeutral}};
  const core::Image preview =
      RenderPreview(model.points(), layers, parameter + " \u00b1" + s + "\u03c3", framed);

  // A legend band under the views: −σ, 0, +σ.
  constexpr int kLegendBand = 30;
  core::Image image(preview.width, preview.height + kLegendBand, kWhite);
  std::copy(preview.pixels.begin(), preview.pixels.end(), image.pixels.begin());
  Canvas canvas(image);
  const std::pair<std::string, core::Rgb> entries[3] = {{"\u2212" + s + "\u03c3", kNomogramMinus},
                                                        {"0", kNomogramNeutral},
                                                        {"+" + s + "\u03c3", kNomogramPlus}};
  constexpr int kSwatch = 14, kGap = 6, kSpacing = 28;
  int total = 0;
  for (const auto& [label, colour] : entries) {
    total += kSwatch + kGap + TextWidth(label, kTitleScale) + kSpacing;
  }
  total -= kSpacing;
  int x = (image.width - total) / 2;
  const int y = preview.height + (kLegendBand - TextHeight(kTitleScale)) / 2;
  canvas.Fill(0, preview.height, image.width, preview.height + 1);
  canvas.Paint(kRule);
  for (const auto& [label, colour] : entries) {
    canvas.Dot(x + kSwatch / 2.0, y + TextHeight(kTitleScale) / 2.0, 4.5);
    canvas.Paint(colour);
    canvas.Text(x + kSwatch + kGap, y, label, kTitleScale);
    canvas.Paint(kInk);
    x += kSwatch + kGap + TextWidth(label, kTitleScale) + kSpacing;
  }
  return image;
}

}  // namespace plavis::tracker
