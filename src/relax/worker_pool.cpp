// Fork-join worker pool for the relaxation passes (ALGORITHM.md §13 "Scheduling"). A job is
// one atomic word (job number, task count, next task); threads claim tasks by compare-and-swap,
// so a claim can never slip into the next job, and the caller waits only for claimed tasks to
// return, never for a worker that did not get to run. Workers spin for a while between jobs (the
// passes of one Lloyd iteration follow each other within microseconds), then sleep in
// std::atomic::wait.
#include "relax/worker_pool.h"

#include <algorithm>

namespace isoremesh::relaxation {

namespace {

// About 20–100 µs of polling before a thread goes to sleep.
constexpr int kSpins = 4000;
constexpr std::uint64_t kFieldMask = (std::uint64_t{1} << 24) - 1;

constexpr std::uint64_t pack(std::uint32_t job, std::uint64_t front, std::uint64_t back) {
  return (std::uint64_t{job & 0xFFFFU} << 48) | (front << 24) | back;
}
constexpr std::uint64_t front_of(std::uint64_t w) { return (w >> 24) & kFieldMask; }
constexpr std::uint64_t back_of(std::uint64_t w) { return w & kFieldMask; }

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace

WorkerPool::WorkerPool(int threads) {
  const int hardware = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  const int n = threads > 0 ? std::min(threads, hardware) : hardware;
  workers_.reserve(static_cast<std::size_t>(n - 1));
  try {
    for (int i = 1; i < n; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
  } catch (...) {
    shut_down();
    throw;
  }
}

WorkerPool::~WorkerPool() { shut_down(); }

void WorkerPool::shut_down() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

void WorkerPool::take_tasks(int thread) {
  // The caller takes tasks from the front, the workers from the back: callers number tasks in
  // mesh order, so each thread keeps to its own part of the mesh from one job to the next, and
  // the vertex data it reads were mostly written by itself (not moved between the cores' caches).
  const bool from_front = thread == 0;
  // Returns are counted here and added to done_ once, when the job has no tasks left: an atomic
  // add per task would move done_'s cache line between the cores for every task. The claimed
  // tasks not yet added keep the job open, so fn_, context_ and tasks_ stay this job's.
  std::uint32_t returned = 0;
  std::uint32_t total = 0;
  std::uint64_t w = work_.load(std::memory_order_acquire);
  for (;;) {
    const std::uint64_t front = front_of(w), back = back_of(w);
    if (front >= back) break;
    const std::uint64_t claimed = from_front ? front : back - 1;
    const std::uint64_t next = from_front ? w + (std::uint64_t{1} << 24) : w - 1;
    if (!work_.compare_exchange_weak(w, next, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
    total = tasks_;
    if (!cancelled_.load(std::memory_order_relaxed)) {
      try {
        fn_(context_, static_cast<std::size_t>(claimed), thread);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
        cancelled_.store(true, std::memory_order_relaxed);
      }
    }
    ++returned;
    w = work_.load(std::memory_order_acquire);
  }
  if (returned > 0 && done_.fetch_add(returned, std::memory_order_acq_rel) + returned == total)
    done_.notify_one();
}

void WorkerPool::worker_loop(int thread) {
  std::uint32_t seen = 0;
  for (;;) {
    std::uint32_t g = generation_.load(std::memory_order_acquire);
    for (int i = 0; i < kSpins && g == seen; ++i) {
      cpu_relax();
      g = generation_.load(std::memory_order_acquire);
    }
    while (g == seen) {
      generation_.wait(seen, std::memory_order_acquire);
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    if (stop_.load(std::memory_order_relaxed)) return;
    take_tasks(thread);
  }
}

void WorkerPool::run_erased(std::size_t tasks, TaskFn fn, const void* context) {
  if (tasks == 0) return;
  if (workers_.empty() || tasks == 1) {
    for (std::size_t k = 0; k < tasks; ++k) fn(context, k, 0);
    return;
  }
  if (tasks > kFieldMask) {
    // Larger jobs than the counter can hold run as consecutive jobs.
    for (std::size_t first = 0; first < tasks; first += kFieldMask) {
      const std::size_t count = std::min<std::size_t>(kFieldMask, tasks - first);
      struct Offset {
        TaskFn fn;
        const void* context;
        std::size_t first;
      } offset{fn, context, first};
      run_erased(
          count,
          [](const void* c, std::size_t k, int thread) {
            const auto* o = static_cast<const Offset*>(c);
            o->fn(o->context, o->first + k, thread);
          },
          &offset);
    }
    return;
  }
  fn_ = fn;
  context_ = context;
  error_ = nullptr;
  cancelled_.store(false, std::memory_order_relaxed);
  done_.store(0, std::memory_order_relaxed);
  tasks_ = static_cast<std::uint32_t>(tasks);
  ++job_;
  work_.store(pack(job_, 0, tasks), std::memory_order_release);
  generation_.store(job_, std::memory_order_release);
  generation_.notify_all();
  take_tasks(0);
  const auto total = static_cast<std::uint32_t>(tasks);
  std::uint32_t done = done_.load(std::memory_order_acquire);
  for (int i = 0; i < kSpins && done != total; ++i) {
    cpu_relax();
    done = done_.load(std::memory_order_acquire);
  }
  while (done != total) {
    done_.wait(done, std::memory_order_acquire);
    done = done_.load(std::memory_order_acquire);
  }
  if (error_) std::rethrow_exception(error_);
}

}  // namespace isoremesh::relaxation
