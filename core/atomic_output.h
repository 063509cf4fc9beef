#pragma once
// Output that is never half-written: files and folders are written under a temporary name
// next to their destination and renamed into place only when complete.

#include <filesystem>
#include <fstream>
#include <string>

namespace plavis::core {

/// A file written to "<path>.tmp-<pid>" and renamed to `path` by Commit(). If the object is
/// destroyed without Commit() (an exception, an early return), the temporary file is removed
/// and `path` is left as it was.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return stream_; }
  /// Flushes, checks the stream, fsyncs and renames into place. Throws Error on failure.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::ofstream stream_;
  bool committed_ = false;
};

/// Writes `content` to `path` atomically.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

/// A folder built under "<path>.partial-<pid>" and swapped into place by Commit(): readers never
/// see a mix of old and new files. Without Commit() the partial folder is removed.
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path path);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  /// The temporary folder to write into.
  const std::filesystem::path& staging() const { return staging_; }
  /// Replaces `path` (if it exists) by the staging folder.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

/// Creates the parent folders of an output path if needed and checks that the parent is
/// writable; throws InputError naming the path otherwise. Commands call it before long work so
/// that a bad --out fails at once.
void PrepareOutputParent(const std::filesystem::path& path);

/// Reads a whole file; throws InputError naming the file when it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace plavis::core
