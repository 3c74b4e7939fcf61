// The relaxation's fork-join pool: every task runs exactly once per job for any thread count,
// thread indices stay in range, jobs can follow each other without pause or after the workers
// went to sleep, and an exception in a task reaches the caller.
#include "relax/worker_pool.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace isoremesh {
namespace {

using relaxation::WorkerPool;

TEST(WorkerPool, EveryTaskRunsOnce) {
  for (int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    EXPECT_GE(pool.size(), 1);
    EXPECT_LE(pool.size(), threads);
    for (std::size_t tasks : {0UL, 1UL, 2UL, 7UL, 1000UL}) {
      std::vector<int> count(tasks, 0);
      std::vector<int> thread_of(tasks, -1);
      pool.run(tasks, [&](std::size_t k, int thread) {
        ++count[k];  // each k is owned by the one call that gets it
        thread_of[k] = thread;
      });
      for (std::size_t k = 0; k < tasks; ++k) {
        EXPECT_EQ(count[k], 1) << "threads " << threads << " tasks " << tasks << " k " << k;
        EXPECT_GE(thread_of[k], 0);
        EXPECT_LT(thread_of[k], pool.size());
      }
    }
  }
}

TEST(WorkerPool, ManyShortJobsAndJobsAfterSleep) {
  WorkerPool pool(2);
  std::vector<long> sums(64, 0);
  for (int job = 0; job < 2000; ++job) {
    pool.run(sums.size(), [&](std::size_t k, int) { sums[k] += static_cast<long>(k); });
    if (job % 500 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // workers go to sleep
  }
  for (std::size_t k = 0; k < sums.size(); ++k) EXPECT_EQ(sums[k], 2000L * static_cast<long>(k));
}

TEST(WorkerPool, ExceptionsReachTheCaller) {
  WorkerPool pool(2);
  EXPECT_THROW(pool.run(100,
                        [](std::size_t k, int) {
                          if (k == 37) throw std::runtime_error("task 37");
                        }),
               std::runtime_error);
  // The pool is still usable afterwards.
  std::vector<int> count(50, 0);
  pool.run(count.size(), [&](std::size_t k, int) { ++count[k]; });
  for (int c : count) EXPECT_EQ(c, 1);
}

}  // namespace
}  // namespace isoremesh
