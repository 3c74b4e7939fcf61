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
#include "huge_pages.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <unistd.h>
#endif

namespace isoremesh::cli {

void use_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__)
  const char* off = std::getenv("ISOREMESH_HUGE_PAGES");
  if (off != nullptr && std::strcmp(off, "0") == 0) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb") != nullptr)
    return;  // set, or restarted
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload != nullptr && std::strstr(preload, "vgpreload") != nullptr)
    return;  // Valgrind would lose the process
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

}  // namespace isoremesh::cli
