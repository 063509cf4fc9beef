#include "tracker/appearance/appearance_figures.h"

#include <algorithm>
#include <cmath>

namespace plavis::tracker {

namespace {

std::uint8_t Byte(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

template <typename Colour>
core::Image Draw(const TextureSpace& space, const std::vector<std::uint8_t>& valid, int scale,
                 core::Rgb background, Colour colour) {
  core::Image image(space.width * scale, space.height * scale, background);
  for (int t = 0; t < space.texel_count(); ++t) {
    if (!valid.empty() && !valid[t]) continue;
    const core::Rgb c = colour(t);
    for (int dy = 0; dy < scale; ++dy) {
      for (int dx = 0; dx < scale; ++dx)
        image.at(space.col[t] * scale + dx, space.row[t] * scale + dy) = c;
    }
  }
  return image;
}

}  // namespace

core::Image TextureImage(const TextureSpace& space, const float* rgb,
                         const std::vector<std::uint8_t>& valid, int scale, core::Rgb background) {
  return Draw(space, valid, scale, background, [&](int t) {
    return core::Rgb{Byte(rgb[3 * t]), Byte(rgb[3 * t + 1]), Byte(rgb[3 * t + 2])};
  });
}

core::Image SignedTextureImage(const TextureSpace& space, const float* values,
                               const std::vector<std::uint8_t>& valid, int scale) {
  double peak = 0;
  for (int t = 0; t < space.texel_count(); ++t) {
    if (!valid.empty() && !valid[t]) continue;
    for (int c = 0; c < 3; ++c) peak = std::max(peak, std::abs(double{values[3 * t + c]}));
  }
  const double gain = peak > 0 ? 127 / peak : 0;
  return Draw(space, valid, scale, {255, 255, 255}, [&](int t) {
    return core::Rgb{Byte(128 + gain * values[3 * t]), Byte(128 + gain * values[3 * t + 1]),
                     Byte(128 + gain * values[3 * t + 2])};
  });
}

core::Image ScalarTextureImage(const TextureSpace& space, const std::vector<double>& values,
                               const std::vector<std::uint8_t>& valid, double max, int scale) {
  const double gain = max > 0 ? 255 / max : 0;
  return Draw(space, valid, scale, {255, 255, 255}, [&](int t) {
    const std::uint8_t g = Byte(gain * values[t]);
    return core::Rgb{g, g, g};
  });
}

core::Image Tile(const std::vector<core::Image>& images, int columns, int gap,
                 core::Rgb background) {
  if (images.empty()) return {};
  columns = std::max(1, std::min<int>(columns, static_cast<int>(images.size())));
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  int cell_w = 0, cell_h = 0;
  for (const auto& i : images)
    cell_w = std::max(cell_w, i.width), cell_h = std::max(cell_h, i.height);
  core::Image out(columns * cell_w + (columns - 1) * gap, rows * cell_h + (rows - 1) * gap,
                  background);
  for (std::size_t k = 0; k < images.size(); ++k) {
    const int x0 = static_cast<int>(k % columns) * (cell_w + gap);
    const int y0 = static_cast<int>(k / columns) * (cell_h + gap);
    for (int y = 0; y < images[k].height; ++y) {
      for (int x = 0; x < images[k].width; ++x) out.at(x0 + x, y0 + y) = images[k].at(x, y);
    }
  }
  return out;
}

core::Image FromBgr(const cv::Mat& bgr) {
  core::Image out(bgr.cols, bgr.rows);
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3) out.at(x, y) = {p[2], p[1], p[0]};
  }
  return out;
}

}  // namespace plavis::tracker
