#include "core/image.h"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"

namespace plavis::core {
namespace fs = std::filesystem;

static_assert(sizeof(Rgb) == 3, "PNG rows are written straight from Image::pixels");

namespace {

// libpng reports errors through a callback that must not return. The callback records the
// message and longjmps back to the setjmp in Encode/Decode below; those functions hold no C++
// object with a destructor, so nothing is skipped by the jump (libpng's own state is released by
// the RAII owners in the callers).
struct PngErrors {
  char message[256] = "";
};

[[noreturn]] void OnPngError(png_structp png, png_const_charp message) {
  auto* errors = static_cast<PngErrors*>(png_get_error_ptr(png));
  std::snprintf(errors->message, sizeof(errors->message), "%s", message);
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}  // e.g. a known-incorrect sRGB profile

std::string Reason(const PngErrors& errors) {
  return errors.message[0] != '\0' ? errors.message : "unknown libpng error";
}

// ---------------------------------------------------------------------------------------------
// Writing.

class PngWriter {
 public:
  explicit PngWriter(PngErrors* errors) {
    png_ = png_create_write_struct(PNG_LIBPNG_VER_STRING, errors, OnPngError, OnPngWarning);
    if (png_ != nullptr) info_ = png_create_info_struct(png_);
  }
  ~PngWriter() { png_destroy_write_struct(&png_, info_ != nullptr ? &info_ : nullptr); }
  PngWriter(const PngWriter&) = delete;
  PngWriter& operator=(const PngWriter&) = delete;
  bool ok() const { return png_ != nullptr && info_ != nullptr; }
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

void WriteToStream(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::ofstream*>(png_get_io_ptr(png));
  out->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(length));
  if (!*out) png_error(png, "write failed");
}

void FlushStream(png_structp png) { static_cast<std::ofstream*>(png_get_io_ptr(png))->flush(); }

/// Encodes the whole image; false (message in the error record) when libpng fails.
bool Encode(png_structp png, png_infop info, std::ofstream* out, const Image& image) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, out, WriteToStream, FlushStream);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, reinterpret_cast<png_const_bytep>(&image.at(0, y)));
  }
  png_write_end(png, nullptr);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Reading.

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

class PngReader {
 public:
  explicit PngReader(PngErrors* errors) {
    png_ = png_create_read_struct(PNG_LIBPNG_VER_STRING, errors, OnPngError, OnPngWarning);
    if (png_ != nullptr) info_ = png_create_info_struct(png_);
  }
  ~PngReader() { png_destroy_read_struct(&png_, info_ != nullptr ? &info_ : nullptr, nullptr); }
  PngReader(const PngReader&) = delete;
  PngReader& operator=(const PngReader&) = delete;
  bool ok() const { return png_ != nullptr && info_ != nullptr; }
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

/// Reads the header after the signature and sets the transformations to 8-bit RGB: palette
/// expanded, gray to RGB, 16 bits stripped, alpha dropped, interlacing undone. False on error.
bool DecodeHeader(png_structp png, png_infop info, std::FILE* file, png_uint_32* width,
                  png_uint_32* height, png_size_t* row_bytes) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  *width = png_get_image_width(png, info);
  *height = png_get_image_height(png, info);
  *row_bytes = png_get_rowbytes(png, info);
  return true;
}

bool DecodeRows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

}  // namespace

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  if (w < 0 || h < 0)
    throw Error("image of negative size " + std::to_string(w) + " x " + std::to_string(h));
  pixels.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill);
}

void WritePng(const fs::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    throw Error(path.string() + ": cannot write a " + std::to_string(image.width) + " x " +
                std::to_string(image.height) + " image with " +
                std::to_string(image.pixels.size()) + " pixels as PNG");
  }
  AtomicFile file(path);  // "<path>.tmp-<pid>", renamed by Commit(), removed otherwise
  PngErrors errors;
  PngWriter writer(&errors);
  if (!writer.ok()) throw Error(path.string() + ": cannot set up libpng");
  if (!Encode(writer.png(), writer.info(), &file.stream(), image)) {
    throw Error(path.string() + ": cannot write PNG: " + Reason(errors));
  }
  file.Commit();
}

Image ReadPng(const fs::path& path) {
  File file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  png_byte signature[8] = {};
  if (std::fread(signature, 1, sizeof(signature), file.get()) != sizeof(signature) ||
      png_sig_cmp(signature, 0, sizeof(signature)) != 0) {
    throw InputError(path.string() + ": not a PNG file (bad signature)");
  }
  PngErrors errors;
  PngReader reader(&errors);
  if (!reader.ok()) throw Error(path.string() + ": cannot set up libpng");
  png_uint_32 width = 0, height = 0;
  png_size_t row_bytes = 0;
  if (!DecodeHeader(reader.png(), reader.info(), file.get(), &width, &height, &row_bytes)) {
    throw InputError(path.string() + ": invalid PNG: " + Reason(errors));
  }
  if (row_bytes != static_cast<png_size_t>(width) * 3) {
    throw InputError(path.string() + ": unsupported PNG layout (" + std::to_string(row_bytes) +
                     " bytes per row for " + std::to_string(width) + " RGB pixels)");
  }
  Image image(static_cast<int>(width), static_cast<int>(height));
  std::vector<png_bytep> rows(height);
  for (png_uint_32 y = 0; y < height; ++y) {
    rows[y] = reinterpret_cast<png_bytep>(&image.at(0, static_cast<int>(y)));
  }
  if (!DecodeRows(reader.png(), reader.info(), rows.data())) {
    throw InputError(path.string() + ": invalid PNG: " + Reason(errors));
  }
  return image;
}

}  // namespace plavis::core
