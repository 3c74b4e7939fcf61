// Measurement helper of the benchmark driver (bench/driver.py): runs one command the way
// /usr/bin/time does and reports its wall time and peak resident set size.
// Usage: bench_driver_measure RESULT_FILE PROGRAM [ARGS...]
// Writes "wall_seconds peak_rss_kib exit_code" to RESULT_FILE (exit_code is 128 + signal for a
// signal); PROGRAM's stdout and stderr are inherited. Exists because the kernel carries the parent's
// resident set over into the child's ru_maxrss across fork and exec: a Python parent would add its own
// ~10 MiB to every figure, this small process adds about 1 MiB, like GNU time.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_driver_measure RESULT_FILE PROGRAM [ARGS...]\n");
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    std::fprintf(stderr, "bench_driver_measure: fork: %s\n", std::strerror(errno));
    return 2;
  }
  if (pid == 0) {
    execvp(argv[2], argv + 2);
    std::fprintf(stderr, "bench_driver_measure: cannot run %s: %s\n", argv[2], std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) {
      std::fprintf(stderr, "bench_driver_measure: wait4: %s\n", std::strerror(errno));
      return 2;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::FILE* out = std::fopen(argv[1], "w");
  if (out == nullptr) {
    std::fprintf(stderr, "bench_driver_measure: cannot write %s: %s\n", argv[1], std::strerror(errno));
    return 2;
  }
  std::fprintf(out, "%.6f %ld %d\n", wall, usage.ru_maxrss, code);
  std::fclose(out);
  return 0;
}
