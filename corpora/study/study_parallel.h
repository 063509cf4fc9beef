#pragma once
// Work spread over a few threads, and a progress bar they share.

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "core/json.h"
#include "core/progress.h"

namespace plavis::study {

/// Runs body(i) for i = 0 … count − 1 on min(threads, count) threads (the calling thread is
/// not one of them), items taken in order; `thread_exit` (when set) runs on each worker
/// thread after its last item (to release per-thread resources such as GL contexts). After a
/// failure no new item starts; the first exception is rethrown once every thread has joined.
void ParallelFor(int count, int threads, const std::function<void(int)>& body,
                 const std::function<void()>& thread_exit = {});

/// The 1-, 5- and 15-minute load averages (/proc/loadavg), or null where not available: the
/// figures of speed depend on what else the machine runs.
core::Json LoadAverage();

/// The studies' clock, and the seconds since `start` on it.
using StudyClock = std::chrono::steady_clock;
double Since(StudyClock::time_point start);

/// What a study records of the machine at its start: {"cpus", "load_average_start"} (the end's
/// load average is added when it finishes).
core::Json MachineJson();

/// core::Progress updated from several threads (one update at a time).
class SharedProgress {
 public:
  SharedProgress(std::string label, std::int64_t total, bool quiet);
  /// One more item done.
  void Step();
  void Finish();

 private:
  std::mutex mutex_;
  core::Progress progress_;
  std::int64_t done_ = 0;
};

}  // namespace plavis::study
