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

/// Writes an 8-bit RGB PNG (as "<path>.tmp-<pid>", then renamed: core::AtomicFile). Throws Error
/// naming the file on failure (libpng's own message included); the destination is then untouched.
void WritePng(const std::filesystem::path& path, const Image& image);
/// Reads a PNG as 8-bit RGB: RGB and RGBA (alpha dropped, not composited), gray and gray-alpha
/// (gray copied to R, G and B), palette (expanded) and 16-bit (stripped to the high byte).
/// Throws InputError naming the file when it cannot be opened, is not a PNG or is corrupt.
Image ReadPng(const std::filesystem::path& path);

}  // namespace plavis::core
