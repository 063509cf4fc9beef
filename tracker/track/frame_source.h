#pragma once
// The frames of a video to track: any file OpenCV's FFmpeg backend reads (MP4, WebM, AVI, MKV,
// ...) through cv::VideoCapture, or a folder of numbered images (PNG, JPEG, ...) read with
// cv::imread in numerical order. Frames come out as 8-bit BGR (CV_8UC3, B first), OpenCV's own
// order, which the tracker's costs read as they are (no conversion per frame), whatever the
// source's pixel format; ToImage gives core::Image's RGB.

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/image.h"

namespace cv {
class VideoCapture;
}

namespace plavis::tracker {

struct FrameSourceOptions {
  /// Frame rate to report for a folder of images (a folder has none of its own); unset: none.
  std::optional<double> folder_fps;
  /// Throws core::InputError naming 'folder_fps' unless it is unset or finite and > 0.
  void Check() const;
};

/// A sequential reader of frames. Movable, not copyable; one thread.
class FrameSource {
 public:
  /// Opens `path`: a folder is read as numbered images, anything else as a video file.
  /// Folder: every file with an image extension (.png .jpg .jpeg .bmp .tif .tiff .ppm .pgm,
  /// any case) is a frame; its number is the last run of digits in its name ("frame_0012.png"
  /// → 12); frames are sorted by number (gaps allowed). Other files are ignored.
  /// Video: opened with the FFmpeg backend; the first frame is decoded at once.
  /// Throws core::InputError naming the path when it does not exist, is a video OpenCV cannot
  /// open or decode, or a folder with no image, an image without a number, two images with
  /// the same number (both named); and bad options.
  static FrameSource Open(const std::filesystem::path& path,
                          const FrameSourceOptions& options = {});

  FrameSource(FrameSource&&) noexcept;
  FrameSource& operator=(FrameSource&&) noexcept;
  ~FrameSource();

  /// Reads the next frame into `bgr` (8-bit BGR, width() × height(); the buffer is reused
  /// when it already has that size). Returns false after the last frame. Throws
  /// core::InputError naming the file when an image of a folder cannot be read or its size
  /// differs from the first frame's, or when a video frame changes size.
  bool Next(cv::Mat& bgr);

  const std::filesystem::path& path() const { return path_; }
  bool is_folder() const { return !files_.empty(); }
  int width() const { return width_; }
  int height() const { return height_; }
  /// Frames in the folder; for a video, the count its container states (CAP_PROP_FRAME_COUNT,
  /// which FFmpeg may estimate for some formats); unset when unknown.
  std::optional<int> frame_count() const { return frame_count_; }
  /// The video's frame rate (CAP_PROP_FPS), or FrameSourceOptions::folder_fps; unset when
  /// unknown.
  std::optional<double> fps() const { return fps_; }
  /// Frames returned by Next so far.
  int frames_read() const { return frames_read_; }
  /// The image files of a folder, in frame order (empty for a video).
  const std::vector<std::filesystem::path>& files() const { return files_; }

 private:
  FrameSource() = default;
  void ReadImage(const std::filesystem::path& file, cv::Mat& bgr) const;

  std::filesystem::path path_;
  std::vector<std::filesystem::path> files_;
  std::unique_ptr<cv::VideoCapture> video_;
  cv::Mat first_;  // the first video frame, decoded by Open (BGR), until Next returns it
  bool has_first_ = false;
  int width_ = 0, height_ = 0;
  std::optional<int> frame_count_;
  std::optional<double> fps_;
  int frames_read_ = 0;
};

/// A copy of an 8-bit BGR frame as a core::Image (RGB; e.g. to write it with core::WritePng).
/// Throws core::InputError unless `bgr` is CV_8UC3.
core::Image ToImage(const cv::Mat& bgr);

}  // namespace plavis::tracker
