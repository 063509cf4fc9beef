#include "stimuli/set/crossfade.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace plavis::stimuli {

core::Image CrossfadeFrame(const std::vector<core::Image>& natural,
                           const std::vector<core::Image>& plf, int f, int hold) {
  const int n = static_cast<int>(plf.size());
  const double w = std::clamp((double(f) / std::max(1, n - 1) - 0.25) / 0.5, 0.0, 1.0);
  const core::Image& na = natural[std::min<std::size_t>(f / hold, natural.size() - 1)];
  const core::Image& pl = plf[f];
  core::Image img(pl.width, pl.height);
  auto mix = [&](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround((1 - w) * x + w * y));
  };
  for (std::size_t p = 0; p < img.pixels.size(); ++p)
    img.pixels[p] = {mix(na.pixels[p].r, pl.pixels[p].r), mix(na.pixels[p].g, pl.pixels[p].g),
                     mix(na.pixels[p].b, pl.pixels[p].b)};
  return img;
}

core::Image PreviewSheet(const std::vector<core::Image>& natural,
                         const std::vector<core::Image>& plf, int hold) {
  const int n = static_cast<int>(plf.size());
  const core::Image& pb = plf[n / 2];
  const core::Image& pa = natural[std::min<std::size_t>((n / 2) / hold, natural.size() - 1)];
  core::Image sheet(pa.width + pb.width, std::max(pa.height, pb.height));
  for (int y = 0; y < pa.height; ++y)
    for (int x = 0; x < pa.width; ++x) sheet.at(x, y) = pa.at(x, y);
  for (int y = 0; y < pb.height; ++y)
    for (int x = 0; x < pb.width; ++x) sheet.at(pa.width + x, y) = pb.at(x, y);
  return sheet;
}

}  // namespace plavis::stimuli
