#include "core/atomic_output.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>
#include <system_error>

#include "core/error.h"

namespace plavis::core {
namespace fs = std::filesystem;

namespace {

std::string Suffix(const char* kind) { return std::string(kind) + std::to_string(::getpid()); }

void FsyncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void PrepareOutputParent(const fs::path& path) {
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (!fs::is_directory(parent, ec)) {
    throw InputError(path.string() + ": cannot create the folder '" + parent.string() + "'");
  }
  if (::access(parent.c_str(), W_OK) != 0) {
    throw InputError(path.string() + ": the folder '" + parent.string() + "' is not writable");
  }
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  PrepareOutputParent(path_);
  temp_ = path_;
  temp_ += "." + Suffix("tmp-");
  stream_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!stream_) {
    throw InputError(path_.string() + ": cannot create the output file (" + std::strerror(errno) +
                     ")");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::Commit() {
  stream_.flush();
  if (!stream_) throw Error(temp_.string() + ": write failed");
  stream_.close();
  FsyncPath(temp_);
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) throw Error(path_.string() + ": cannot rename into place: " + ec.message());
  committed_ = true;
}

void WriteFileAtomically(const fs::path& path, const std::string& content) {
  AtomicFile file(path);
  file.stream() << content;
  file.Commit();
}

AtomicDirectory::AtomicDirectory(fs::path path) : path_(std::move(path)) {
  while (!path_.empty() && !path_.has_filename()) path_ = path_.parent_path();  // "out/" → "out"
  PrepareOutputParent(path_);
  std::error_code ec;
  if (fs::exists(path_, ec) && !fs::is_directory(path_, ec)) {
    throw InputError(path_.string() + ": exists and is not a folder");
  }
  staging_ = path_;
  staging_ += "." + Suffix("partial-");
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) {
    throw InputError(path_.string() + ": cannot create the output folder (" + ec.message() + ")");
  }
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void AtomicDirectory::Commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(path_, ec)) {
    old = path_;
    old += "." + Suffix("old-");
    fs::remove_all(old, ec);
    fs::rename(path_, old, ec);
    if (ec)
      throw Error(path_.string() + ": cannot move the previous output aside: " + ec.message());
  }
  fs::rename(staging_, path_, ec);
  if (ec) throw Error(path_.string() + ": cannot rename into place: " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace plavis::core
