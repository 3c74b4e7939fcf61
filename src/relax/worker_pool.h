// A small fork-join pool of std::threads for the relaxation (ALGORITHM.md §13): the calling
// thread and T−1 workers claim tasks [0, n) from an atomic counter. Which thread runs a task
// never matters to the callers (each task writes only its own slots), so results do not depend
// on the thread count. Synchronisation is by C++ atomics only (spin briefly, then
// std::atomic::wait), which ThreadSanitizer understands, unlike TBB's uninstrumented scheduler.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace isoremesh::relaxation {

class WorkerPool {
 public:
  //! threads <= 0: one per hardware thread. The pool never runs more threads than the machine
  //! has: on an oversubscribed machine the extra workers would only contend.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  //! Threads taking part in run(), the caller included.
  [[nodiscard]] int size() const { return static_cast<int>(workers_.size()) + 1; }

  //! Calls body(k, thread) exactly once for each k in [0, tasks), on any of the threads, and
  //! returns when all calls have returned; thread in [0, size()) names the calling thread (for
  //! per-thread scratch storage; 0 is the caller of run()). A worker that is not running when a
  //! job starts (e.g. preempted on a busy machine) is not waited for: the threads that are
  //! running take all tasks. If calls throw, the remaining tasks are skipped and the first
  //! exception is rethrown here. At most 2^24 − 1 tasks; not reentrant.
  template <class Body>
  void run(std::size_t tasks, const Body& body) {
    run_erased(
        tasks,
        [](const void* context, std::size_t k, int thread) {
          (*static_cast<const Body*>(context))(k, thread);
        },
        &body);
  }

 private:
  using TaskFn = void (*)(const void*, std::size_t, int);
  void run_erased(std::size_t tasks, TaskFn fn, const void* context);
  void worker_loop(int thread);
  // Claims and runs tasks of the current job until it has none left.
  void take_tasks(int thread);
  void shut_down();

  std::vector<std::thread> workers_;
  // The current job; written by the caller before it publishes the job in work_, and read only
  // by a thread that has claimed one of its tasks (so the job cannot have ended meanwhile).
  TaskFn fn_ = nullptr;
  const void* context_ = nullptr;
  std::uint32_t tasks_ = 0;
  std::atomic<bool> cancelled_{false};
  std::uint32_t job_ = 0;
  // The words the threads write while they work, each on a cache line of its own, apart from the
  // job above: the threads claim tasks from work_ all through a job, spinning workers poll
  // generation_ between jobs, and done_ takes one add per thread and job.
  // work_: job number (16 bits, against ABA), then the unclaimed tasks [front, back) (24 bits
  // each): thread 0 claims at the front, the workers at the back.
  alignas(64) std::atomic<std::uint64_t> work_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};  // the job number, for sleeping workers
  std::atomic<bool> stop_{false};
  alignas(64) std::atomic<std::uint32_t> done_{0};  // tasks of the current job that have returned
  std::mutex error_mutex_;
  std::exception_ptr error_;
};

}  // namespace isoremesh::relaxation
