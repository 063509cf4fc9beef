#pragma once
// Video encoding of rendered stimuli, separate from muxing (a VCV's video is the same at every
// SNR: it is encoded once and muxed with each of its audio tracks by WriteStimulus).
//
// MP4 carries H.264 (libx264), WebM carries VP9 (libvpx-vp9); both in yuv420p, BT.601 limited
// range, at an exact constant frame rate: time base 1/fps, pts = frame index, duration 1.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/image.h"
#include "stimuli/av/container.h"

struct AVCodecParameters;

namespace plavis::stimuli {

/// An exact frame rate num/den frames per second, e.g. {50, 1}, {25, 1} or {30000, 1001}.
struct Rational {
  int num = 0;
  int den = 1;
  double ToDouble() const { return static_cast<double>(num) / den; }
};

inline constexpr int kDefaultX264Crf = 20;  ///< visually transparent for point-light faces
inline constexpr int kDefaultVp9Crf = 32;   ///< libvpx's constant-quality scale (0-63)

/// Encoder settings. Defaults are chosen for 384×576 point-light and natural videos: constant
/// quality rather than a bitrate, and encoders fast enough to build 32 videos in seconds.
struct VideoOptions {
  /// Constant rate factor; -1 means the codec's default above (x264 20, VP9 32).
  int crf = -1;
  /// x264 speed preset (x264's own names, "ultrafast" ... "placebo").
  std::string x264_preset = "veryfast";
  /// x264's macroblock-tree rate control. Off by default: with it, libx264 r3095 (Debian 12)
  /// gives different bytes from one encoder instance to the next in the same process on
  /// AVX-512 machines (2 runs in 8 differ; none with mbtree off, or with AVX-512 masked), and
  /// the stimulus set must be reproducible. Costs a few percent of bitrate at equal crf.
  bool x264_mbtree = false;
  /// libvpx-vp9 speed with the "realtime" deadline: 0 (slow) to 8 (fastest); row-mt is on.
  int vp9_cpu_used = 8;
  /// Encoder threads. 1 makes x264's output byte-identical from run to run.
  int threads = 1;
  /// Key frame interval in frames; 0 means one key frame per second (round(fps)).
  int gop = 0;

  /// Throws core::InputError naming the field when a value is out of range.
  void Check() const;
};

/// One compressed video frame, timestamps in the video's time base 1/fps.
struct EncodedPacket {
  std::vector<std::uint8_t> data;
  std::int64_t pts = 0;
  std::int64_t dts = 0;
  std::int64_t duration = 1;
  bool key = false;
};

/// A finished video stream: codec parameters (with the global headers) and all its packets in
/// decoding order. Movable, immutable once built by VideoEncoder::Finish.
class EncodedVideo {
 public:
  EncodedVideo(EncodedVideo&&) noexcept;
  EncodedVideo& operator=(EncodedVideo&&) noexcept;
  ~EncodedVideo();

  Container container() const { return container_; }
  int width() const { return width_; }
  int height() const { return height_; }
  Rational fps() const { return fps_; }
  int frame_count() const { return frame_count_; }
  /// frame_count / fps, in seconds.
  double duration_s() const { return frame_count_ / fps_.ToDouble(); }
  const std::vector<EncodedPacket>& packets() const { return packets_; }
  /// The codec parameters for the muxer (libavcodec's struct; owned by this object).
  const AVCodecParameters& codec_parameters() const { return *parameters_; }

 private:
  friend class VideoEncoder;
  struct ParametersDeleter {
    void operator()(AVCodecParameters* p) const;
  };
  EncodedVideo() = default;

  Container container_ = Container::kMp4;
  int width_ = 0, height_ = 0;
  Rational fps_;
  int frame_count_ = 0;
  std::vector<EncodedPacket> packets_;
  std::unique_ptr<AVCodecParameters, ParametersDeleter> parameters_;
};

/// Encodes RGB frames into H.264 (kMp4) or VP9 (kWebm).
///
///   VideoEncoder encoder(Container::kMp4, 384, 576, {50, 1}, {});
///   for (const core::Image& frame : frames) encoder.Add(frame);
///   EncodedVideo video = encoder.Finish();
class VideoEncoder {
 public:
  /// Opens the encoder. Throws core::InputError when width or height is not a positive even
  /// number (yuv420p halves both for chroma), when the frame rate is not positive, or when an
  /// option is out of range; core::Error when the encoder cannot be opened.
  VideoEncoder(Container container, int width, int height, Rational fps,
               const VideoOptions& options = {});
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;
  ~VideoEncoder();

  /// Converts one RGB frame to yuv420p with libswscale (BT.601 matrix, limited range 16-235,
  /// bicubic chroma filter) and encodes it as frame number frame_count(). Throws
  /// core::InputError when the image size differs from the encoder's, core::Error after Finish.
  void Add(const core::Image& rgb);
  /// Frames added so far.
  int frame_count() const;
  /// Flushes the encoder and returns the stream. The encoder cannot be used afterwards.
  EncodedVideo Finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace plavis::stimuli
