//! \file mesh.h
//! The indexed triangle mesh that isoremesh reads, remeshes and writes.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "isoremesh/vec3.h"

namespace isoremesh {

using Index = std::uint32_t;
inline constexpr Index kInvalidIndex = ~Index{0};

using Triangle = std::array<Index, 3>;

//! A triangle mesh as flat arrays: #V positions, #F triangles of vertex indices (counter-clockwise
//! seen from outside), and optional named per-vertex scalar properties (each of size #V), e.g. a
//! user density read from a PLY property.
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> faces;
  std::map<std::string, std::vector<double>> vertex_properties;

  [[nodiscard]] std::size_t num_vertices() const { return positions.size(); }
  [[nodiscard]] std::size_t num_faces() const { return faces.size(); }
};

//! A point on a mesh surface: a face and barycentric coordinates with respect to its three
//! corners, b[i] >= 0 and b[0] + b[1] + b[2] == 1 (the paper's "barycentric reference").
struct SurfacePoint {
  Index face = kInvalidIndex;
  std::array<double, 3> bary{1.0, 0.0, 0.0};
};

//! The 3D position of a surface point, always evaluated in the same order so that it is
//! bit-for-bit reproducible.
inline Vec3 evaluate(const TriangleMesh& mesh, const SurfacePoint& p) {
  const Triangle& t = mesh.faces[p.face];
  return p.bary[0] * mesh.positions[t[0]] + p.bary[1] * mesh.positions[t[1]] +
         p.bary[2] * mesh.positions[t[2]];
}

}  // namespace isoremesh
