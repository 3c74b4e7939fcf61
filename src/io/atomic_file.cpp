// Atomic output: a temporary file in the target's folder (so the final rename(2) stays on one
// file system and is atomic), written through a large buffer, renamed only when complete.
#include "io/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <system_error>

#include "isoremesh/errors.h"

namespace isoremesh::io {
namespace {

std::string error_text(int error) { return std::error_code(error, std::generic_category()).message(); }

// A name unlikely to collide; O_EXCL catches the rest.
std::uint64_t unique_suffix(unsigned attempt) {
  static std::atomic<std::uint64_t> counter{0};
  std::uint64_t x = static_cast<std::uint64_t>(::getpid()) * 0x9e3779b97f4a7c15ULL;
  x ^= static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  x ^= (counter.fetch_add(1) + attempt) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 31)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 29);
}

}  // namespace

AtomicOutputFile::AtomicOutputFile(std::filesystem::path target) : target_(std::move(target)) {
  const std::filesystem::path folder = target_.parent_path();
  const std::string base = fmt::format(".{}.tmp-", target_.filename().string());
  int error = 0;
  for (unsigned attempt = 0; attempt < 64; ++attempt) {
    temp_ = folder / fmt::format("{}{:012x}", base, unique_suffix(attempt) & 0xffffffffffffULL);
    // 0666 so that the final file gets the usual permissions (subject to the umask).
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ >= 0) break;
    error = errno;
    if (error != EEXIST) break;
  }
  if (fd_ < 0) {
    temp_.clear();
    throw IOError(fmt::format("cannot write '{}': cannot create a temporary file in '{}': {}",
                              target_.string(), folder.empty() ? "." : folder.string(), error_text(error)));
  }
  buffer_ = std::make_unique_for_overwrite<char[]>(kCapacity);
}

AtomicOutputFile::~AtomicOutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicOutputFile::fail(std::string_view what, int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
  throw IOError(fmt::format("cannot write '{}': {}: {}", target_.string(), what, error_text(error)));
}

void AtomicOutputFile::write_through(const void* data, std::size_t size) {
  if (fd_ < 0) throw IOError(fmt::format("cannot write '{}': file already closed", target_.string()));
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", errno);
    }
    if (n == 0) fail("write failed", EIO);
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void AtomicOutputFile::flush() {
  const std::size_t size = used_;
  used_ = 0;
  write_through(buffer_.get(), size);
}

void AtomicOutputFile::commit() {
  flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int error = errno;
    fail("closing the temporary file failed", error);
  }
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int error = errno;
    fail(fmt::format("renaming '{}' failed", temp_.string()), error);
  }
  temp_.clear();
}

}  // namespace isoremesh::io
