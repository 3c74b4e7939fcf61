// Shared helpers for the resampling tests: small procedural meshes, a minimal binary PLY reader
// for the shared benchmark meshes (the resample tests do not link the io stage), and a soup
// checker (Euler characteristic, edge manifoldness, orientation).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "isoremesh/mesh.h"
#include "mesh/reference_mesh.h"

namespace isoremesh::test {

//! A regular n × n grid of the unit square split into 2n² right triangles (counter-clockwise
//! seen from +z), optionally with a diagonal direction alternating per cell.
inline TriangleMesh grid(int n, bool alternate = false) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back({double(i) / n, double(j) / n, 0.0});
  auto id = [n](int i, int j) { return static_cast<Index>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Index a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (alternate && (i + j) % 2 == 1) {
        m.faces.push_back({a, b, d});
        m.faces.push_back({b, c, d});
      } else {
        m.faces.push_back({a, b, c});
        m.faces.push_back({a, c, d});
      }
    }
  return m;
}

//! One triangle with the given corners.
inline TriangleMesh single_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  TriangleMesh m;
  m.positions = {a, b, c};
  m.faces = {{0, 1, 2}};
  return m;
}

//! The regular octahedron (genus 0, 6 vertices, 8 faces).
inline TriangleMesh octahedron() {
  TriangleMesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

//! Reads a binary little-endian PLY with scalar vertex properties x, y, z (float or double, any
//! others skipped) and `list uchar int|uint` faces. Returns nothing if the file is absent.
inline std::optional<TriangleMesh> read_binary_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string line;
  std::size_t nv = 0, nf = 0;
  std::string element;
  std::vector<std::pair<std::string, int>> vertex_props;  // name, byte size
  int face_index_size = 4;
  auto size_of = [](const std::string& type) {
    if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
    if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
    if (type == "double" || type == "float64") return 8;
    return 4;
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    if (word == "element") {
      ss >> element;
      if (element == "vertex") ss >> nv;
      if (element == "face") ss >> nf;
    } else if (word == "property") {
      std::string type;
      ss >> type;
      if (type == "list") {
        std::string count_type, index_type;
        ss >> count_type >> index_type;
        face_index_size = size_of(index_type);
      } else if (element == "vertex") {
        std::string name;
        ss >> name;
        vertex_props.emplace_back(name, size_of(type));
      }
    } else if (word == "end_header") {
      break;
    }
  }
  TriangleMesh m;
  m.positions.resize(nv);
  std::vector<char> record;
  for (std::size_t v = 0; v < nv; ++v) {
    double xyz[3] = {0, 0, 0};
    for (const auto& [name, size] : vertex_props) {
      char buf[8];
      in.read(buf, size);
      double value = 0;
      if (size == 4) {
        float f;
        std::memcpy(&f, buf, 4);
        value = f;
      } else if (size == 8) {
        std::memcpy(&value, buf, 8);
      }
      if (name == "x") xyz[0] = value;
      if (name == "y") xyz[1] = value;
      if (name == "z") xyz[2] = value;
    }
    m.positions[v] = {xyz[0], xyz[1], xyz[2]};
  }
  m.faces.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    unsigned char count = 0;
    in.read(reinterpret_cast<char*>(&count), 1);
    if (count != 3) return std::nullopt;
    for (int k = 0; k < 3; ++k) {
      std::uint32_t index = 0;
      in.read(reinterpret_cast<char*>(&index), face_index_size);
      m.faces[f][static_cast<std::size_t>(k)] = index;
    }
  }
  if (!in) return std::nullopt;
  return m;
}

//! Combinatorial facts about a triangle soup over vertex ids [0, num_vertices).
struct SoupTopology {
  std::size_t used_vertices = 0;
  std::size_t edges = 0;
  std::size_t boundary_edges = 0;
  std::size_t faces = 0;
  std::size_t repeated_directed_edges = 0;  //!< > 0: inconsistent orientation or > 2 faces on an edge
  std::size_t degenerate_faces = 0;         //!< faces with a repeated vertex id
  [[nodiscard]] long long euler() const {
    return static_cast<long long>(used_vertices) - static_cast<long long>(edges) +
           static_cast<long long>(faces);
  }
};

inline SoupTopology soup_topology(std::size_t num_vertices, const std::vector<Triangle>& triangles) {
  SoupTopology s;
  s.faces = triangles.size();
  std::vector<std::uint8_t> used(num_vertices, 0);
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) ++s.degenerate_faces;
    for (int i = 0; i < 3; ++i) {
      const std::uint64_t a = t[static_cast<std::size_t>(i)];
      const std::uint64_t b = t[static_cast<std::size_t>((i + 1) % 3)];
      used[a] = 1;
      directed.push_back((a << 32) | b);
    }
  }
  s.used_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
  std::sort(directed.begin(), directed.end());
  for (std::size_t i = 1; i < directed.size(); ++i)
    if (directed[i] == directed[i - 1]) ++s.repeated_directed_edges;
  std::size_t half_edges_with_twin = 0;
  for (std::uint64_t e : directed) {
    const std::uint64_t twin = (e << 32) | (e >> 32);
    if (std::binary_search(directed.begin(), directed.end(), twin)) ++half_edges_with_twin;
  }
  s.boundary_edges = directed.size() - half_edges_with_twin;
  s.edges = half_edges_with_twin / 2 + s.boundary_edges;
  return s;
}

inline SoupTopology reference_topology(const ReferenceMesh& R) {
  return soup_topology(R.num_vertices(), R.faces);
}

}  // namespace isoremesh::test
