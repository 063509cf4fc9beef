// The builder's worker threads (stimuli/set/job_pool.h).
#include "stimuli/set/job_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace plavis::stimuli {
namespace {

TEST(RunJobs, EveryJobRunsOnceAndEveryThreadEnds) {
  std::vector<std::atomic<int>> runs(10);
  std::atomic<int> done{0}, ended{0};
  RunJobs(
      10, 3, nullptr, &done,
      [&](int i) {
        ++runs[i];
        ++done;
      },
      [&] { ++ended; });
  for (int i = 0; i < 10; ++i) EXPECT_EQ(runs[i].load(), 1) << i;
  EXPECT_EQ(done.load(), 10);
  EXPECT_EQ(ended.load(), 3);
  // More threads than jobs: one thread per job; no job: one thread all the same.
  ended = 0;
  RunJobs(
      2, 8, nullptr, &done, [](int) {}, [&] { ++ended; });
  EXPECT_EQ(ended.load(), 2);
  ended = 0;
  RunJobs(
      0, 8, nullptr, &done, [](int) {}, [&] { ++ended; });
  EXPECT_EQ(ended.load(), 1);
}

TEST(RunJobs, TheFirstErrorIsRethrownOnceTheWorkersHaveStopped) {
  std::atomic<int> done{0}, ended{0}, after{0};
  try {
    RunJobs(
        100, 1, nullptr, &done,
        [&](int i) {
          if (i == 4) throw std::runtime_error("job 4");
          if (i > 4) ++after;
        },
        [&] { ++ended; });
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job 4");
  }
  EXPECT_EQ(after.load(), 0);  // one thread: nothing ran after the failing job
  EXPECT_EQ(ended.load(), 1);
}

}  // namespace
}  // namespace plavis::stimuli
