#pragma once
// The stimulus builder's worker threads: a fixed number of jobs shared by a few threads, the
// calling thread drawing the progress bar.

#include <atomic>
#include <functional>

#include "core/progress.h"

namespace plavis::stimuli {

/// Runs jobs 0 … count − 1 on min(threads, count) worker threads (at least one), each taking
/// the next job number until none is left; the calling thread updates `progress` (may be null)
/// from `done_counter` every 50 ms until every worker has stopped. `thread_end` (may be empty)
/// runs on each worker thread before it ends (per-thread resources such as GL contexts). The
/// first exception of a job stops the workers from taking new jobs and is rethrown once they
/// have all stopped.
void RunJobs(int count, int threads, core::Progress* progress, std::atomic<int>* done_counter,
             const std::function<void(int)>& job, const std::function<void()>& thread_end = {});

}  // namespace plavis::stimuli
