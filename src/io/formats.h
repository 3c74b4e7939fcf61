// The per-format readers and writers behind read_mesh() / write_mesh(), one source file each
// (obj.cpp, off.cpp, ply.cpp, stl.cpp), and the pieces they share.
#pragma once

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/atomic_file.h"
#include "isoremesh/io.h"
#include "isoremesh/mesh.h"

namespace isoremesh::io {

TriangleMesh read_obj(std::string_view data, std::string_view name, const ReadOptions& options);
TriangleMesh read_off(std::string_view data, std::string_view name, const ReadOptions& options);
TriangleMesh read_ply(std::string_view data, std::string_view name, const ReadOptions& options);
TriangleMesh read_stl(std::string_view data, std::string_view name, const ReadOptions& options);

// Writers get a mesh whose face indices are in range and whose properties have #V values.
void write_obj(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options);
void write_off(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options);
void write_ply(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options);
void write_stl(AtomicOutputFile& out, const TriangleMesh& mesh, const WriteOptions& options);

//! The largest vertex count a reader accepts (indices are 32-bit, kInvalidIndex is reserved).
inline constexpr std::uint64_t kMaxVertices = kInvalidIndex - 1;

//! Why a polygon with more than three sides was refused.
inline std::string polygon_rejected_message(std::size_t face, std::size_t sides) {
  return fmt::format(
      "face {} has {} sides, but only triangles are supported (fan-triangulate polygons with "
      "--triangulate, or ReadOptions::triangulate_polygons in the library)",
      face, sides);
}

//! Appends the fan triangulation (c0, ci, ci+1) of a polygon given in file order.
inline void add_polygon(std::vector<Triangle>& faces, const Index* corners, std::size_t sides) {
  for (std::size_t i = 1; i + 1 < sides; ++i) faces.push_back({corners[0], corners[i], corners[i + 1]});
}

//! Writes a number with full double precision or as the nearest float.
inline void write_coordinate(AtomicOutputFile& out, double value, bool single_precision) {
  if (single_precision) {
    out.write_number_single(value);
  } else {
    out.write_number(value);
  }
}

}  // namespace isoremesh::io
