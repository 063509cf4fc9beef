#pragma once
// Helpers of the stimuli/av tests (header-only: tests/CMakeLists.txt compiles *_test.cc only):
// synthetic frames and sounds, and the FFmpeg command-line tools (ffprobe, ffmpeg) as an
// independent reader of the files written by the module.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/image.h"
#include "stimuli/av/video_encoder.h"

namespace plavis::stimuli::testing {

/// Runs a shell command and returns its stdout; fails the test (ADD_FAILURE) on a nonzero exit.
inline std::string Run(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) {
    ADD_FAILURE() << "cannot run " << command;
    return {};
  }
  std::string out;
  std::array<char, 1 << 16> buffer;
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe.get())) > 0) out.append(buffer.data(), n);
  const int status = pclose(pipe.release());
  if (status != 0) ADD_FAILURE() << command << " exited with status " << status;
  return out;
}

/// ffprobe's value of one entry ("stream=codec_name", possibly followed by more ffprobe options
/// such as "-read_intervals %+#1") of the stream `selector` ("v:0", "a:0").
inline std::string Probe(const std::filesystem::path& file, const std::string& selector,
                         const std::string& entry) {
  std::string value =
      Run("ffprobe -v error -select_streams " + selector + " -show_entries " + entry +
          " -of default=noprint_wrappers=1:nokey=1 '" + file.string() + "'");
  while (!value.empty() && (value.back() == '\n' || value.back() == '\r')) value.pop_back();
  return value;
}

/// The pts (s) of every decoded frame of stream `selector`, as ffprobe reports them.
inline std::vector<double> ProbeFrameTimes(const std::filesystem::path& file,
                                           const std::string& selector) {
  std::istringstream in(Run("ffprobe -v error -select_streams " + selector +
                            " -show_entries frame=pts_time -of csv=p=0 '" + file.string() + "'"));
  std::vector<double> times;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) times.push_back(std::stod(line));
  }
  return times;
}

/// The mean of each decoded luma plane, from `ffmpeg -f rawvideo -pix_fmt gray`.
inline std::vector<double> DecodeLumaMeans(const std::filesystem::path& file, int width,
                                           int height) {
  const std::string raw = Run("ffmpeg -v error -i '" + file.string() +
                              "' -map 0:v:0 -fps_mode passthrough -f rawvideo -pix_fmt gray -");
  const std::size_t frame_bytes = static_cast<std::size_t>(width) * height;
  std::vector<double> means;
  for (std::size_t start = 0; start + frame_bytes <= raw.size(); start += frame_bytes) {
    double sum = 0;
    for (std::size_t i = 0; i < frame_bytes; ++i) sum += static_cast<unsigned char>(raw[start + i]);
    means.push_back(sum / frame_bytes);
  }
  return means;
}

/// The decoded audio as mono float at `rate` Hz, from `ffmpeg -f f32le`.
inline std::vector<float> DecodeAudio(const std::filesystem::path& file, int rate) {
  const std::string raw = Run("ffmpeg -v error -i '" + file.string() +
                              "' -map 0:a:0 -f f32le -ac 1 -ar " + std::to_string(rate) + " -");
  std::vector<float> samples(raw.size() / sizeof(float));
  std::memcpy(samples.data(), raw.data(), samples.size() * sizeof(float));
  return samples;
}

/// The top-level box types of an ISO BMFF (MP4) file, in order, read from its bytes.
inline std::vector<std::string> TopLevelBoxes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<std::string> boxes;
  for (;;) {
    unsigned char header[16];
    if (!in.read(reinterpret_cast<char*>(header), 8)) break;
    std::uint64_t size = (std::uint64_t{header[0]} << 24) | (std::uint64_t{header[1]} << 16) |
                         (std::uint64_t{header[2]} << 8) | header[3];
    boxes.emplace_back(reinterpret_cast<char*>(header + 4), 4);
    std::uint64_t header_size = 8;
    if (size == 1) {  // 64-bit "largesize" follows the type
      if (!in.read(reinterpret_cast<char*>(header + 8), 8)) break;
      size = 0;
      for (int i = 8; i < 16; ++i) size = (size << 8) | header[i];
      header_size = 16;
    } else if (size == 0) {  // extends to the end of the file
      break;
    }
    if (size < header_size) break;
    in.seekg(static_cast<std::streamoff>(size - header_size), std::ios::cur);
  }
  return boxes;
}

/// `count` black frames of width × height except frame `white` (-1: none), which is white.
inline std::vector<core::Image> FlashFrames(int width, int height, int count, int white) {
  std::vector<core::Image> frames;
  for (int i = 0; i < count; ++i) {
    frames.emplace_back(width, height, i == white ? core::Rgb{255, 255, 255} : core::Rgb{0, 0, 0});
  }
  return frames;
}

/// Encodes frames into a video.
inline EncodedVideo Encode(Container container, const std::vector<core::Image>& frames,
                           Rational fps, const VideoOptions& options = {}) {
  VideoEncoder encoder(container, frames.at(0).width, frames.at(0).height, fps, options);
  for (const core::Image& frame : frames) encoder.Add(frame);
  return encoder.Finish();
}

}  // namespace plavis::stimuli::testing
