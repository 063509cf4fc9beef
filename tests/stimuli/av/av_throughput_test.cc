// Throughput of the stimuli/av module at the experiment's size (384×576, 50 frames/s), for
// docs/notes-av.md. Disabled in normal runs (timings depend on the machine's load); run with
//   build/tests/stimuli_av_tests --gtest_also_run_disabled_tests --gtest_filter='AvThroughput.*'

#include <gtest/gtest.h>

#include <cmath>
#include <ctime>
#include <iostream>
#include <optional>

#include "core/random.h"
#include "stimuli/av/decode_back.h"
#include "stimuli/av/stimulus_writer.h"
#include "stimuli/av/video_encoder.h"
#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

// The A/V offset limit of the stimulus build's check (docs/STIMULI.md, "A/V files and their
// check").
constexpr double kOffsetTolerance_s = 0.002;

constexpr int kWidth = 384, kHeight = 576, kFrames = 60;  // 1.2 s at 50 frames/s

// A point-light-like sequence: about 400 white 2×2 dots on black on an ellipse of about
// 12 cm on screen, moving slightly from frame to frame (the content the builder encodes).
std::vector<core::Image> PointLightFrames() {
  core::Rng rng(core::kDefaultSeed);
  std::vector<std::pair<double, double>> dots;
  for (int i = 0; i < 400; ++i) {
    const double angle = 2 * M_PI * core::UniformUnit(rng);
    const double radius = std::sqrt(core::UniformUnit(rng));
    dots.emplace_back(kWidth / 2 + 110 * radius * std::cos(angle),
                      kHeight / 2 + 170 * radius * std::sin(angle));
  }
  std::vector<core::Image> frames;
  for (int f = 0; f < kFrames; ++f) {
    core::Image image(kWidth, kHeight);
    const double open = 8 * std::sin(2 * M_PI * f / 30.0);
    for (const auto& [x0, y0] : dots) {
      const int x = static_cast<int>(x0);
      const int y = static_cast<int>(y0 + (y0 > kHeight / 2 + 60 ? open : 0));
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          if (x + dx >= 0 && x + dx < kWidth && y + dy >= 0 && y + dy < kHeight) {
            image.at(x + dx, y + dy) = {255, 255, 255};
          }
        }
      }
    }
    frames.push_back(std::move(image));
  }
  return frames;
}

// Processor time of this process (all threads), so that the figures do not depend on what
// else the shared machine runs; the module's encoders and decoders use one thread each.
double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

TEST(AvThroughput, DISABLED_EncodeMuxDecode) {
  const std::vector<core::Image> frames = PointLightFrames();
  core::Rng rng(core::kDefaultSeed);
  std::vector<float> speech(static_cast<std::size_t>(1.5 * 22050));
  for (float& x : speech) x = static_cast<float>(0.1 * core::Gaussian(rng));
  const AudioInput audio{speech.data(), speech.size(), 22050, 0.0};
  const plavis::testing::TempDir dir;
  for (Container container : {Container::kMp4, Container::kWebm}) {
    const std::string name(ContainerName(container));
    const int repeats = 3;
    double start = CpuSeconds();
    std::optional<EncodedVideo> video;
    for (int r = 0; r < repeats; ++r) {
      VideoEncoder encoder(container, kWidth, kHeight, {50, 1});
      for (const core::Image& frame : frames) encoder.Add(frame);
      video.emplace(encoder.Finish());
    }
    const double encode_fps = repeats * kFrames / (CpuSeconds() - start);
    std::size_t bytes = 0;
    for (const EncodedPacket& p : video->packets()) bytes += p.data.size();

    // The mux is timed with 1.5 s of audio under a 1.5 s (75-frame) video, as in
    // docs/STIMULI-AV.md ("Measured (throughput)").
    VideoEncoder longer_encoder(container, kWidth, kHeight, {50, 1});
    for (int f = 0; f < 75; ++f) longer_encoder.Add(frames[f % kFrames]);
    const EncodedVideo longer = longer_encoder.Finish();
    const int files = 20;
    start = CpuSeconds();
    for (int m = 0; m < files; ++m) {
      WriteStimulus(dir / ("s" + std::to_string(m) + "." + name), longer, &audio);
    }
    const double mux_s = (CpuSeconds() - start) / files;
    DecodeReport report;
    start = CpuSeconds();
    for (int m = 0; m < files; ++m) {
      report = DecodeBack(dir / ("s" + std::to_string(m) + "." + name), &audio);
    }
    const double decode_s = (CpuSeconds() - start) / files;
    start = CpuSeconds();
    for (int m = 0; m < files; ++m)
      DecodeBack(dir / ("s" + std::to_string(m) + "." + name), nullptr);
    const double decode_without_reference_s = (CpuSeconds() - start) / files;
    std::cout << name << ": encode " << encode_fps << " frames/s (" << bytes / 1024.0 << " KiB for "
              << kFrames << " frames), WriteStimulus " << 1000 * mux_s << " ms/file, DecodeBack "
              << 1000 * decode_s << " ms/file (" << 1000 * decode_without_reference_s
              << " without the offset), offset " << 1000 * report.av_offset_s << " ms\n";
    const double encode_set_s = 32 * kFrames / encode_fps;
    std::cout << name << ": stimulus set, CPU s: 32 encodes " << encode_set_s << " + 558 muxes "
              << 558 * mux_s << " + 558 decode-backs " << 558 * decode_s << " = "
              << encode_set_s + 558 * (mux_s + decode_s) << "\n";
    EXPECT_EQ(report.video_frames, 75);
    EXPECT_NEAR(report.av_offset_s, 0.0, kOffsetTolerance_s);
  }
}

}  // namespace
}  // namespace plavis::stimuli
