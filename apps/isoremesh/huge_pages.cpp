// The remesher allocates and fills large arrays once per stage (reference mesh, mutual
// tessellation, evolving mesh) and then reads the reference mesh at random. On this kind of
// machine (a VM, transparent huge pages in "madvise" mode) page faults and TLB misses of 4 KiB
// pages were a large share of pre-processing and resampling (horse → 6000: pre-process 0.12 s
// with 4 KiB pages, 0.06 s with 2 MiB pages). glibc's malloc asks for huge pages only when the
// tunable glibc.malloc.hugetlb=1 is given at start-up, so the program restarts itself once with
// it. Only timing changes: the output is the same byte for byte.
//
// glibc also serves blocks above a threshold (128 KiB, raised as such blocks are freed) with
// mmap and returns them on free, and trims the heap's top beyond 128 KiB: the stages' arrays of a
// few MiB then fault in fresh pages every time. Higher fixed thresholds keep the pages for reuse:
// horse → 6000 took 7.4k minor page faults and 0.45–0.49 s, and takes 4.4k and 0.42–0.44 s
// (peak RSS 49 → 54 MiB; nefertiti 1.25M → 416k: peak 954 → 946 MiB).
//
// On this kind of machine the first touch of a page is also slow: 11–14 µs for a fresh 4 KiB page
// and 3–4 ms for a fresh 2 MiB one (the host backs guest memory on first use), and a small run
// takes most of its page faults while reading, validating and pre-processing, with the second core
// idle. prefault_heap() lets that core take them: it grows the heap and faults the new pages in on
// a background thread of the lowest priority (madvise MADV_POPULATE_WRITE, then a one-byte read
// per page through process_vm_readv, because a populated page can still fault on first access
// here). The kernel does both; the thread never touches memory the program uses. It stops when
// resampling starts: in the relaxation both cores work, and a worker it displaced would hold up
// the others at the end of every pass.
#include "huge_pages.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <thread>
#endif

namespace isoremesh::cli {

namespace {

// Whether the environment variable `name` is "0".
[[maybe_unused]] bool switched_off(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr && std::strcmp(value, "0") == 0;
}

// Whether Valgrind's preload library is in the process.
[[maybe_unused]] bool under_valgrind() {
  const char* preload = std::getenv("LD_PRELOAD");
  return preload != nullptr && std::strstr(preload, "vgpreload") != nullptr;
}

std::atomic<bool> prefault_stopped{false};

}  // namespace

void use_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__)
  if (switched_off("ISOREMESH_HUGE_PAGES")) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb") != nullptr)
    return;                      // set, or restarted
  if (under_valgrind()) return;  // Valgrind would lose the process
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  if (!std::getline(thp, modes) || modes.find("[never]") != std::string::npos) return;
  std::string value = tunables != nullptr && *tunables != '\0' ? std::string(tunables) + ":" : std::string();
  value += "glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // exec failed: run as we are, without the tunable in the environment of child processes.
  if (tunables != nullptr) {
    setenv("GLIBC_TUNABLES", tunables, 1);
  } else {
    unsetenv("GLIBC_TUNABLES");
  }
#else
  (void)argv;
#endif
}

void tune_allocator() {
#if defined(__linux__) && defined(__GLIBC__)
  constexpr int kMmapThreshold = 32 << 20;  // glibc's upper limit on 64-bit systems
  constexpr int kTrimThreshold = 64 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
#endif
}

void stop_prefault() { prefault_stopped.store(true, std::memory_order_relaxed); }

void prefault_heap(std::size_t bytes) {
#if defined(__linux__) && defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__)
  constexpr std::size_t kPage = 4096;
  constexpr std::size_t kStep = std::size_t{2} << 20;  // populated per call
  constexpr int kDefaultTopPad = 128 * 1024;           // glibc's M_TOP_PAD default
  if (bytes < kStep || bytes > (std::size_t{1} << 30)) return;
  if (switched_off("ISOREMESH_PREFAULT") || under_valgrind()) return;  // Valgrind: not glibc's malloc
  // The next growth of the heap adds `bytes` at its top, where the following allocations go.
  mallopt(M_TOP_PAD, static_cast<int>(bytes));
  void* probe = std::malloc(64);
  mallopt(M_TOP_PAD, kDefaultTopPad);
  if (probe == nullptr) return;
  const auto start = (reinterpret_cast<std::uintptr_t>(probe) + 2 * kPage) & ~std::uintptr_t{kPage - 1};
  std::free(probe);
  void* brk_now = sbrk(0);
  if (brk_now == reinterpret_cast<void*>(-1)) return;
  const auto end = reinterpret_cast<std::uintptr_t>(brk_now) & ~std::uintptr_t{kPage - 1};
  if (end <= start) return;
  try {
    std::thread([start, end] {
      setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 19);  // this thread only (Linux)
      std::array<char, kStep / kPage> sink{};
      std::array<iovec, kStep / kPage> local{}, remote{};
      for (std::uintptr_t a = start; a < end; a += kStep) {
        if (prefault_stopped.load(std::memory_order_relaxed)) return;
        const std::uintptr_t b = std::min(end, a + kStep);
        if (madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE) != 0) return;
        std::size_t n = 0;
        for (std::uintptr_t q = a; q < b; q += kPage, ++n) {
          local[n] = {&sink[n], 1};
          remote[n] = {reinterpret_cast<void*>(q), 1};
        }
        if (process_vm_readv(getpid(), local.data(), n, remote.data(), n, 0) < 0) return;
      }
    }).detach();
  } catch (...) {
    // No thread: the pages fault in where they are first used, as without this.
  }
#else
  (void)bytes;
#endif
}

}  // namespace isoremesh::cli
