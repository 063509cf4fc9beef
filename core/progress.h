#pragma once
// Progress reporting on stderr for long commands (results go to stdout or files).

#include <chrono>
#include <cstdint>
#include <string>

namespace plavis::core {

/// A progress bar on stderr: redrawn in place on a terminal, a line every 10 % otherwise (so
/// logs stay readable). Silent when quiet. Not thread-safe: update from one thread.
class Progress {
 public:
  Progress(std::string label, std::int64_t total, bool quiet = false);
  ~Progress();
  /// Sets the number of items done.
  void Update(std::int64_t done);
  /// Final line with the elapsed time.
  void Finish();

 private:
  void Draw(bool final);

  std::string label_;
  std::int64_t total_;
  std::int64_t done_ = 0;
  bool quiet_;
  bool tty_;
  bool finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace plavis::core
