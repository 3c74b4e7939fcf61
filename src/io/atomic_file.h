// Atomic file output: everything goes to a temporary file next to the target, which is renamed
// over the target only when complete, so a failed write never leaves a half-written mesh.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string_view>

namespace isoremesh::io {

class AtomicOutputFile {
 public:
  //! Creates the temporary file ".<name>.tmp-<unique>" in the target's folder.
  //! \throw IOError if it cannot be created (e.g. the folder does not exist).
  explicit AtomicOutputFile(std::filesystem::path target);
  //! Removes the temporary file unless commit() succeeded.
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  void write(const void* data, std::size_t size) {
    if (size > kCapacity - used_) {
      flush();
      if (size > kCapacity) {
        write_through(data, size);
        return;
      }
    }
    std::memcpy(buffer_.get() + used_, data, size);
    used_ += size;
  }
  void write(std::string_view text) { write(text.data(), text.size()); }
  void put(char c) {
    if (used_ == kCapacity) flush();
    buffer_[used_++] = c;
  }
  //! Room for at least `size` bytes (size <= 4096); fill them, then call advance().
  char* reserve(std::size_t size) {
    if (size > kCapacity - used_) flush();
    return buffer_.get() + used_;
  }
  void advance(std::size_t size) { used_ += size; }

  //! Shortest decimal form that reads back to exactly `value` (at most 17 significant digits).
  void write_number(double value) {
    char* p = reserve(32);
    advance(static_cast<std::size_t>(std::to_chars(p, p + 32, value).ptr - p));
  }
  //! Shortest decimal form of the float nearest to `value` (at most 9 significant digits).
  void write_number_single(double value) {
    char* p = reserve(32);
    advance(static_cast<std::size_t>(std::to_chars(p, p + 32, static_cast<float>(value)).ptr - p));
  }
  void write_number(std::uint64_t value) {
    char* p = reserve(24);
    advance(static_cast<std::size_t>(std::to_chars(p, p + 24, value).ptr - p));
  }

  //! Flushes, closes and renames the temporary file over the target.
  //! \throw IOError on any failure (the temporary file is removed).
  void commit();

  [[nodiscard]] const std::filesystem::path& target() const { return target_; }

 private:
  static constexpr std::size_t kCapacity = std::size_t{1} << 20;
  void flush();
  void write_through(const void* data, std::size_t size);
  [[noreturn]] void fail(std::string_view what, int error);

  std::filesystem::path target_;
  std::filesystem::path temp_;
  int fd_ = -1;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
};

}  // namespace isoremesh::io
