// Mesh I/O entry points: the format from the file extension, the whole file read in one go
// (the readers then parse memory, which is what makes them fast), and the checks every writer
// relies on before an atomic write.
#include "isoremesh/io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <system_error>

#include "io/atomic_file.h"
#include "io/formats.h"
#include "isoremesh/errors.h"

namespace isoremesh {
namespace {

std::string error_text(int error) { return std::error_code(error, std::generic_category()).message(); }

// The whole content of a file: regular files are mapped (no copy, pages faulted in one go),
// pipes and devices read into a growing buffer.
class FileData {
 public:
  FileData() = default;
  FileData(const FileData&) = delete;
  FileData& operator=(const FileData&) = delete;
  ~FileData() {
    if (mapped_ != nullptr) ::munmap(mapped_, size_);
  }
  [[nodiscard]] std::string_view view() const {
    return {mapped_ != nullptr ? static_cast<const char*>(mapped_) : buffer_.get(), size_};
  }

  static std::unique_ptr<FileData> read(const std::filesystem::path& path);

 private:
  void* mapped_ = nullptr;
  std::unique_ptr<char[]> buffer_;
  std::size_t size_ = 0;
};

// Closes the descriptor on every path out of FileData::read().
struct FileDescriptor {
  int fd = -1;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

std::unique_ptr<FileData> FileData::read(const std::filesystem::path& path) {
  FileDescriptor file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (file.fd < 0) {
    throw IOError(fmt::format("cannot open '{}': {}", path.string(), error_text(errno)));
  }
  struct stat info {};
  if (::fstat(file.fd, &info) != 0) {
    throw IOError(fmt::format("cannot read '{}': {}", path.string(), error_text(errno)));
  }
  if (S_ISDIR(info.st_mode)) throw IOError(fmt::format("cannot read '{}': it is a directory", path.string()));

  auto data = std::make_unique<FileData>();
  if (S_ISREG(info.st_mode) && info.st_size > 0) {
    data->size_ = static_cast<std::size_t>(info.st_size);
    void* p = ::mmap(nullptr, data->size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, file.fd, 0);
    if (p != MAP_FAILED) {
      ::madvise(p, data->size_, MADV_SEQUENTIAL);
      data->mapped_ = p;
      return data;
    }
    data->size_ = 0;  // fall back to read(2)
  }
  std::size_t capacity =
      S_ISREG(info.st_mode) ? static_cast<std::size_t>(info.st_size) + 1 : std::size_t{1} << 16;
  data->buffer_ = std::make_unique_for_overwrite<char[]>(capacity);
  while (true) {
    if (data->size_ == capacity) {
      auto bigger = std::make_unique_for_overwrite<char[]>(2 * capacity);
      std::memcpy(bigger.get(), data->buffer_.get(), data->size_);
      data->buffer_ = std::move(bigger);
      capacity *= 2;
    }
    const ssize_t n = ::read(file.fd, data->buffer_.get() + data->size_, capacity - data->size_);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IOError(fmt::format("cannot read '{}': {}", path.string(), error_text(errno)));
    }
    if (n == 0) break;
    data->size_ += static_cast<std::size_t>(n);
  }
  return data;
}

// What every writer relies on: indices in range (a writer must never read out of bounds) and
// vertex properties that can be stored.
void check_writable(const std::filesystem::path& path, const TriangleMesh& mesh, MeshFormat format,
                    const WriteOptions& options) {
  const std::size_t nv = mesh.num_vertices();
  // Floats would silently turn large coordinates into infinities.
  if (options.single_precision || (format == MeshFormat::stl && !options.ascii)) {
    constexpr double kFloatMax = std::numeric_limits<float>::max();
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3& p = mesh.positions[v];
      for (int k = 0; k < 3; ++k) {
        if (std::isfinite(p[k]) && std::abs(p[k]) > kFloatMax) {
          throw InvalidInput(
              fmt::format("cannot write '{}' in single precision: vertex {} has the coordinate {} = {}, "
                          "beyond the range of a float",
                          path.string(), v, "xyz"[k], p[k]));
        }
      }
    }
  }
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    for (const Index v : mesh.faces[f]) {
      if (v >= nv) {
        throw InvalidInput(
            fmt::format("cannot write '{}': face {} has a vertex index {} out of range (mesh has {} "
                        "vertices)",
                        path.string(), f, v, nv));
      }
    }
  }
  if (format != MeshFormat::ply) return;  // the other formats have no vertex properties
  for (const auto& [name, values] : mesh.vertex_properties) {
    if (values.size() != nv) {
      throw InvalidInput(fmt::format("cannot write '{}': vertex property '{}' has {} values for {} vertices",
                                     path.string(), name, values.size(), nv));
    }
    bool valid = !name.empty() && name != "x" && name != "y" && name != "z";
    for (const char c : name) valid = valid && std::isgraph(static_cast<unsigned char>(c)) != 0;
    if (!valid) {
      throw InvalidInput(
          fmt::format("cannot write '{}': '{}' is not a valid PLY property name", path.string(), name));
    }
  }
}

}  // namespace

MeshFormat format_from_path(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".obj") return MeshFormat::obj;
  if (extension == ".off") return MeshFormat::off;
  if (extension == ".ply") return MeshFormat::ply;
  if (extension == ".stl") return MeshFormat::stl;
  throw InvalidOptions(fmt::format("'{}': unknown mesh format '{}' (expected .obj, .off, .ply or .stl)",
                                   path.string(), path.extension().string()));
}

TriangleMesh read_mesh_from_memory(std::string_view data, MeshFormat format, std::string_view name,
                                   const ReadOptions& options) {
  if (data.empty()) throw ParseError(fmt::format("{}: the file is empty (0 bytes)", name));
  switch (format) {
    case MeshFormat::obj:
      return io::read_obj(data, name, options);
    case MeshFormat::off:
      return io::read_off(data, name, options);
    case MeshFormat::ply:
      return io::read_ply(data, name, options);
    case MeshFormat::stl:
      return io::read_stl(data, name, options);
  }
  throw InvalidOptions(fmt::format("{}: unknown mesh format", name));
}

TriangleMesh read_mesh(const std::filesystem::path& path, const ReadOptions& options) {
  const MeshFormat format = format_from_path(path);
  const auto data = FileData::read(path);
  return read_mesh_from_memory(data->view(), format, path.string(), options);
}

void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh, const WriteOptions& options) {
  const MeshFormat format = format_from_path(path);
  check_writable(path, mesh, format, options);
  io::AtomicOutputFile out(path);
  switch (format) {
    case MeshFormat::obj:
      io::write_obj(out, mesh, options);
      break;
    case MeshFormat::off:
      io::write_off(out, mesh, options);
      break;
    case MeshFormat::ply:
      io::write_ply(out, mesh, options);
      break;
    case MeshFormat::stl:
      io::write_stl(out, mesh, options);
      break;
  }
  out.commit();
}

void write_text_file(const std::filesystem::path& path, std::string_view contents) {
  io::AtomicOutputFile out(path);
  out.write(contents);
  out.commit();
}

}  // namespace isoremesh
