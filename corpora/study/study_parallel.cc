#include "corpora/study/study_parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <fstream>
#include <thread>
#include <vector>

namespace plavis::study {

void ParallelFor(int count, int threads, const std::function<void(int)>& body,
                 const std::function<void()>& thread_exit) {
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::exception_ptr first;
  const auto work = [&] {
    for (int i = next++; i < count && !failed; i = next++) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!first) first = std::current_exception();
        failed = true;
      }
    }
    if (thread_exit) thread_exit();
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min(threads, count); ++t) pool.emplace_back(work);
  for (auto& thread : pool) thread.join();
  if (first) std::rethrow_exception(first);
}

core::Json LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  if (!(in >> a >> b >> c)) return nullptr;
  return {a, b, c};
}

double Since(StudyClock::time_point start) {
  return std::chrono::duration<double>(StudyClock::now() - start).count();
}

core::Json MachineJson() {
  return {{"cpus", std::thread::hardware_concurrency()}, {"load_average_start", LoadAverage()}};
}

SharedProgress::SharedProgress(std::string label, std::int64_t total, bool quiet)
    : progress_(std::move(label), total, quiet) {}

void SharedProgress::Step() {
  std::lock_guard lock(mutex_);
  progress_.Update(++done_);
}

void SharedProgress::Finish() {
  std::lock_guard lock(mutex_);
  progress_.Finish();
}

}  // namespace plavis::study
