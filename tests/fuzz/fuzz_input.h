#pragma once
// Shared by the fuzz harnesses (tests/fuzz/*.cc): the one expected failure of a parser of
// outside input is core::InputError (a clear message for the user); any other exception, a
// crash, a sanitizer report, a hang or a leak is a bug that libFuzzer reports.
//
// Readers that take a path get the input through a file of their own in /dev/shm (or
// $TMPDIR), made once per process and rewritten for every input.

#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.h"

namespace plavis::fuzz {

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A folder of this process's own, removed at exit.
inline const std::filesystem::path& ScratchDir() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      std::filesystem::path base = std::filesystem::exists("/dev/shm")
                                       ? std::filesystem::path("/dev/shm")
                                       : std::filesystem::temp_directory_path();
      path = base / ("plavis-fuzz-" + std::to_string(::getpid()));
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// Writes `text` to ScratchDir()/name and returns the path.
inline std::filesystem::path WriteScratch(const std::string& name, std::string_view text) {
  const std::filesystem::path path = ScratchDir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  return path;
}

/// Runs `parse`; an InputError is the parser refusing bad input, as it should.
template <typename Parse>
void ExpectParsedOrRefused(Parse parse) {
  try {
    parse();
  } catch (const core::InputError&) {
  }
}

}  // namespace plavis::fuzz
