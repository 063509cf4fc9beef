#pragma once
// An 8-bit RGB image and PNG output through libpng (wrapped in RAII), written atomically.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace plavis::core {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// Row-major RGB pixels, (0, 0) at the top left.
struct Image {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;
  Image() = default;
  Image(int w, int h, Rgb fill = {});
  Rgb& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

/// Writes a PNG (temporary name, then rename). Throws Error naming the file on failure.
void WritePng(const std::filesystem::path& path, const Image& image);
/// Reads an 8-bit RGB or RGBA PNG (alpha dropped). Throws InputError naming the file.
Image ReadPng(const std::filesystem::path& path);

}  // namespace plavis::core
