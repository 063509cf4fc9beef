#include "tracker/track/frame_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <system_error>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {
namespace fs = std::filesystem;
namespace {

bool IsImageFile(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
         ext == ".tiff" || ext == ".ppm" || ext == ".pgm";
}

/// The last run of digits in the file's stem, or nullopt.
std::optional<unsigned long long> FrameNumber(const fs::path& file) {
  const std::string stem = file.stem().string();
  const auto last = std::find_if(stem.rbegin(), stem.rend(),
                                 [](unsigned char c) { return std::isdigit(c) != 0; });
  if (last == stem.rend()) return std::nullopt;
  const auto first =
      std::find_if(last, stem.rend(), [](unsigned char c) { return std::isdigit(c) == 0; });
  std::string digits(first.base(), last.base());
  digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size() - 1));
  if (digits.size() > 18) return std::nullopt;
  return std::stoull(digits);
}

/// The numbered images of a folder in frame order.
std::vector<fs::path> NumberedImages(const fs::path& dir) {
  std::map<unsigned long long, fs::path> by_number;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path file = it->path();
    if (!it->is_regular_file(ec) || !IsImageFile(file)) continue;
    const auto number = FrameNumber(file);
    if (!number) {
      throw core::InputError(file.string() +
                             ": an image of a frame folder must have a frame number in its name "
                             "(e.g. frame_0001.png)");
    }
    const auto [where, inserted] = by_number.emplace(*number, file);
    if (!inserted) {
      throw core::InputError(core::Format("%s and %s: two images with the frame number %llu",
                                          where->second.string().c_str(), file.string().c_str(),
                                          *number));
    }
  }
  if (ec) throw core::InputError(dir.string() + ": cannot list the folder: " + ec.message());
  if (by_number.empty()) {
    throw core::InputError(dir.string() +
                           ": no image in the folder (expected numbered .png, .jpg, .bmp, .tif, "
                           ".ppm or .pgm files)");
  }
  std::vector<fs::path> files;
  for (auto& [number, file] : by_number) files.push_back(std::move(file));
  return files;
}

}  // namespace

void FrameSourceOptions::Check() const {
  if (folder_fps && (!std::isfinite(*folder_fps) || *folder_fps <= 0)) {
    throw core::InputError(
        core::Format("frame source option 'folder_fps': expected a rate > 0, got %g", *folder_fps));
  }
}

FrameSource::FrameSource(FrameSource&&) noexcept = default;
FrameSource& FrameSource::operator=(FrameSource&&) noexcept = default;
FrameSource::~FrameSource() = default;

FrameSource FrameSource::Open(const fs::path& path, const FrameSourceOptions& options) {
  options.Check();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw core::InputError(path.string() + ": no such video or folder");
  FrameSource source;
  source.path_ = path;
  if (fs::is_directory(path, ec)) {
    source.files_ = NumberedImages(path);
    source.frame_count_ = static_cast<int>(source.files_.size());
    source.fps_ = options.folder_fps;
    cv::Mat first;
    source.ReadImage(source.files_.front(), first);
    source.width_ = first.cols;
    source.height_ = first.rows;
    return source;
  }
  try {
    source.video_ = std::make_unique<cv::VideoCapture>(path.string(), cv::CAP_FFMPEG);
    if (!source.video_->isOpened()) {
      throw core::InputError(path.string() +
                             ": not a video that OpenCV's FFmpeg backend can open (or unreadable)");
    }
    if (!source.video_->read(source.first_) || source.first_.empty()) {
      throw core::InputError(path.string() + ": no frame could be decoded from the video");
    }
    const double count = source.video_->get(cv::CAP_PROP_FRAME_COUNT);
    const double fps = source.video_->get(cv::CAP_PROP_FPS);
    if (std::isfinite(count) && count > 0) source.frame_count_ = static_cast<int>(count);
    if (std::isfinite(fps) && fps > 0) source.fps_ = fps;
  } catch (const cv::Exception& e) {
    throw core::InputError(path.string() + ": cannot decode the video: " + e.what());
  }
  source.has_first_ = true;
  source.width_ = source.first_.cols;
  source.height_ = source.first_.rows;
  return source;
}

void FrameSource::ReadImage(const fs::path& file, cv::Mat& bgr) const {
  try {
    bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw core::InputError(file.string() + ": cannot read the image: " + e.what());
  }
  if (bgr.empty()) throw core::InputError(file.string() + ": cannot read the image");
  if (width_ != 0 && (bgr.cols != width_ || bgr.rows != height_)) {
    throw core::InputError(core::Format("%s: %d×%d pixels, but the first frame has %d×%d",
                                        file.string().c_str(), bgr.cols, bgr.rows, width_,
                                        height_));
  }
}

bool FrameSource::Next(cv::Mat& bgr) {
  if (is_folder()) {
    if (frames_read_ >= static_cast<int>(files_.size())) return false;
    ReadImage(files_[static_cast<std::size_t>(frames_read_)], bgr);
  } else if (has_first_) {
    first_.copyTo(bgr);
    has_first_ = false;
    first_.release();
  } else {
    if (!video_->read(bgr) || bgr.empty()) return false;
    if (bgr.cols != width_ || bgr.rows != height_) {
      throw core::InputError(core::Format("%s: frame %d is %d×%d pixels, the first %d×%d",
                                          path_.string().c_str(), frames_read_, bgr.cols, bgr.rows,
                                          width_, height_));
    }
  }
  ++frames_read_;
  return true;
}

core::Image ToImage(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) {
    throw core::InputError("ToImage: expected an 8-bit BGR frame (CV_8UC3)");
  }
  core::Image image(bgr.cols, bgr.rows);
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) image.at(x, y) = {row[x][2], row[x][1], row[x][0]};
  }
  return image;
}

}  // namespace plavis::tracker
