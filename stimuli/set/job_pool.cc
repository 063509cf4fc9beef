#include "stimuli/set/job_pool.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace plavis::stimuli {

void RunJobs(int count, int threads, core::Progress* progress, std::atomic<int>* done_counter,
             const std::function<void(int)>& job, const std::function<void()>& thread_end) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= count) return;
      {
        std::lock_guard lock(error_mutex);
        if (error) return;
      }
      try {
        job(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        return;
      }
    }
  };
  std::atomic<int> running{0};
  auto worker = [&] {
    work();
    if (thread_end) thread_end();
    --running;
  };
  std::vector<std::thread> pool;
  const int n = std::max(1, std::min(threads, count));
  running = n;
  for (int t = 0; t < n; ++t) pool.emplace_back(worker);
  // Until every worker has stopped (all jobs done, or a job failed and the others stopped).
  while (running.load() > 0) {
    if (progress) progress->Update(done_counter->load());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& t : pool) t.join();
  if (progress) progress->Update(done_counter->load());
  if (error) std::rethrow_exception(error);
}

}  // namespace plavis::stimuli
