#pragma once
// Pictures of textures and points for the appearance report (thesis fig. 2.1, 2.3, 2.5, 2.7,
// 2.11): texture vectors drawn on their texel grid, images tiled side by side.

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "core/image.h"
#include "tracker/appearance/texture_space.h"

namespace plavis::tracker {

/// A texture (3 floats per texel, R G B in 0 … 255) on the texel grid, each texel a
/// scale × scale block; texels with valid[t] == 0 (or all, when `valid` is empty, none) and
/// grid cells without a texel are `background`.
core::Image TextureImage(const TextureSpace& space, const float* rgb,
                         const std::vector<std::uint8_t>& valid, int scale,
                         core::Rgb background = {255, 255, 255});

/// A signed vector on the texture (a mode, an eigen-viseme), "normalised vectorially" as the
/// thesis's figures: 128 + 127 v / max |v| per channel value.
core::Image SignedTextureImage(const TextureSpace& space, const float* values,
                               const std::vector<std::uint8_t>& valid, int scale);

/// One value per texel as grey levels from 0 (black) to `max` (white) and beyond (white).
core::Image ScalarTextureImage(const TextureSpace& space, const std::vector<double>& values,
                               const std::vector<std::uint8_t>& valid, double max, int scale);

/// Images side by side in rows of `columns`, `gap` px of `background` between them.
core::Image Tile(const std::vector<core::Image>& images, int columns, int gap = 6,
                 core::Rgb background = {255, 255, 255});

/// An OpenCV BGR image as a core::Image (RGB).
core::Image FromBgr(const cv::Mat& bgr);

}  // namespace plavis::tracker
