// Helpers shared by the I/O tests: a scratch folder, small closed meshes with known topology,
// meshes with awkward doubles for bit-exact round trips, and raw byte access to files.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "isoremesh/mesh.h"
#include "mesh/rng.h"

namespace isoremesh::test {

//! A fresh folder under the system temp folder, removed with its content at the end.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("isoremesh-io-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  //! Names of the entries in the folder.
  [[nodiscard]] std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_))
      names.push_back(e.path().filename().string());
    return names;
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::string bytes(static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0)), '\0');
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

//! Regular octahedron, outward-facing counter-clockwise triangles: 6 vertices, 8 faces, closed.
inline TriangleMesh octahedron() {
  TriangleMesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

//! Unit cube as 12 outward-facing triangles: 8 vertices, closed.
inline TriangleMesh cube() {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  m.faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
             {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}

//! An n x n grid of quads split into triangles, with coordinates of every magnitude and full
//! 53-bit mantissas (plus -0, subnormals, huge values), and a "density" property: the doubles a
//! text writer with too few digits would change.
inline TriangleMesh awkward_grid(int n, std::uint64_t seed) {
  Rng rng(seed);
  TriangleMesh m;
  std::vector<double> density;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double jitter = rng.uniform() * 1e-3;
      Vec3 p{i + jitter, j + rng.uniform() * 1e-3,
             rng.uniform() * std::pow(10.0, static_cast<double>(rng.below(40)) - 20)};
      m.positions.push_back(p);
      density.push_back(std::bit_cast<double>((rng.next() >> 2) | 0x3000000000000000ULL));
    }
  }
  // Special values on a few vertices (z only, so that no face becomes degenerate).
  m.positions[0].z = -0.0;
  m.positions[1].z = 4.9406564584124654e-324;  // smallest subnormal
  m.positions[2].z = 1.7976931348623157e308;   // largest double
  m.positions[3].z = 0.1;
  m.positions[4].z = -2.2250738585072014e-308;  // smallest normal
  m.positions[5].z = 1.0 / 3.0;
  const auto id = [n](int i, int j) { return static_cast<Index>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  m.vertex_properties["density"] = density;
  return m;
}

//! True if every coordinate has the same bits (so -0 differs from +0).
inline bool bit_identical(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (std::bit_cast<std::uint64_t>(a[i][k]) != std::bit_cast<std::uint64_t>(b[i][k])) return false;
    }
  }
  return true;
}

}  // namespace isoremesh::test
