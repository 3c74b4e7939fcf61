// Mesh I/O benchmark: writes and reads a large mesh in every format (binary PLY, ASCII PLY, OBJ,
// OFF, binary STL) and times validation, printing the median of 5 runs as a Markdown table.
// Usage: bench_io_bench [mesh | -] [runs]; without a mesh (or "-"), a 1225 x 1225 height-field grid
// (1.5M vertices, 3M faces, full-precision doubles) is generated. The shared Nefertiti mesh
// (1.25M vertices) is measured too when present.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/io.h"
#include "isoremesh/validate.h"

namespace {

using isoremesh::Index;
using isoremesh::TriangleMesh;
using isoremesh::Vec3;

// A smooth height field with irrational spacing, so that text formats need all 17 digits.
TriangleMesh height_field(int n) {
  TriangleMesh m;
  const double h = std::sqrt(2.0) / n;
  m.positions.reserve(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = i * h;
      const double y = j * h;
      m.positions.push_back({x, y, 0.1 * std::sin(7 * x) * std::cos(5 * y)});
    }
  }
  m.faces.reserve(2 * static_cast<std::size_t>(n - 1) * (n - 1));
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const auto v = static_cast<Index>(j * n + i);
      const auto w = static_cast<Index>(n);
      m.faces.push_back({v, v + 1, v + w + 1});
      m.faces.push_back({v, v + w + 1, v + w});
    }
  }
  return m;
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Timing {
  double wall = 0.0;  // median over the runs, seconds
  double cpu = 0.0;
};

Timing measure(int runs, const std::function<void()>& work) {
  std::vector<double> wall;
  std::vector<double> cpu;
  for (int r = 0; r < runs; ++r) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    work();
    cpu.push_back(cpu_seconds() - c0);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  return {median(wall), median(cpu)};
}

void bench_mesh(const std::string& title, const TriangleMesh& mesh, const std::filesystem::path& folder,
                int runs) {
  fmt::print("\n### {} ({} vertices, {} faces)\n\n", title, mesh.num_vertices(), mesh.num_faces());
  fmt::print("| format | file size | write (wall) | write (CPU) | read (wall) | read (CPU) |\n");
  fmt::print("|---|---:|---:|---:|---:|---:|\n");
  struct Case {
    const char* label;
    const char* file;
    isoremesh::WriteOptions options;
  };
  const Case cases[] = {
      {"PLY binary, double", "bench.ply", {}},
      {"PLY binary, float", "bench_float.ply", {.single_precision = true}},
      {"PLY ASCII, double", "bench_ascii.ply", {.ascii = true}},
      {"OBJ, double", "bench.obj", {}},
      {"OFF, double", "bench.off", {}},
      {"STL binary", "bench.stl", {}},
  };
  for (const Case& c : cases) {
    const auto path = folder / c.file;
    const Timing write = measure(runs, [&] { isoremesh::write_mesh(path, mesh, c.options); });
    std::size_t faces = 0;
    const Timing read = measure(runs, [&] { faces = isoremesh::read_mesh(path).num_faces(); });
    if (faces != mesh.num_faces()) fmt::print(stderr, "warning: {} read back {} faces\n", c.file, faces);
    fmt::print("| {} | {:.1f} MB | {:.3f} s | {:.3f} s | {:.3f} s | {:.3f} s |\n", c.label,
               static_cast<double>(std::filesystem::file_size(path)) / 1e6, write.wall, write.cpu, read.wall,
               read.cpu);
    std::filesystem::remove(path);
  }
  const Timing validate = measure(runs, [&] {
    TriangleMesh copy = mesh;
    isoremesh::validate_mesh(copy, title);
  });
  fmt::print("\nvalidate_mesh (including a copy of the mesh): {:.3f} s wall, {:.3f} s CPU\n", validate.wall,
             validate.cpu);
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const auto folder =
      std::filesystem::temp_directory_path() / fmt::format("isoremesh-io-bench-{}", ::getpid());
  int status = 0;
  try {
    std::filesystem::create_directories(folder);
    fmt::print("## Mesh I/O (median of {} runs)\n", runs);
    if (argc > 1 && std::string(argv[1]) != "-") {
      bench_mesh(argv[1], isoremesh::read_mesh(argv[1]), folder, runs);
    } else {
      bench_mesh("height-field grid 1225 x 1225", height_field(1225), folder, runs);
      const auto nefertiti =
          std::filesystem::path(ISOREMESH_SHARED_DIR) / "meshes" / "nefertiti_x25_1.25M.ply";
      if (std::filesystem::exists(nefertiti)) {
        bench_mesh("nefertiti_x25_1.25M.ply", isoremesh::read_mesh(nefertiti), folder, runs);
      }
    }
  } catch (const isoremesh::Error& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    status = 1;
  }
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
  return status;
}
