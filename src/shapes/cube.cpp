// The cube [-1, 1]^3 with each face a regular n × n quad grid: the standard input with corners
// and crease lines (feature skeleton) of the paper's §4.
#include <fmt/core.h>

#include <array>
#include <map>

#include "isoremesh/shapes.h"
#include "shapes/builder.h"

namespace isoremesh::shapes {

TriangleMesh cube(int subdivisions_per_edge) {
  const int n = subdivisions_per_edge;
  detail::require(n >= 1 && n <= 1000, "cube",
                  fmt::format("subdivisions_per_edge must be in [1, 1000], got {}", n));

  // Lattice points (x, y, z) in [0, n]^3 on the surface, shared by the faces that meet there.
  TriangleMesh mesh;
  std::map<std::array<int, 3>, Index> lattice;
  const auto vertex = [&](const std::array<int, 3>& g) {
    const auto [it, inserted] = lattice.try_emplace(g, static_cast<Index>(mesh.positions.size()));
    if (inserted) {
      const auto coord = [n](int c) { return -1.0 + 2.0 * static_cast<double>(c) / static_cast<double>(n); };
      mesh.positions.push_back({coord(g[0]), coord(g[1]), coord(g[2])});
    }
    return it->second;
  };

  // Each face: a corner and two lattice axes u, v with u × v the outward normal, so the quad
  // corner, +u, +u+v, +v is counter-clockwise seen from outside.
  struct Face {
    std::array<int, 3> origin, u, v;
  };
  const std::array<Face, 6> cube_faces{{
      {{n, 0, 0}, {0, 1, 0}, {0, 0, 1}},  // +x
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},  // -x
      {{0, n, 0}, {0, 0, 1}, {1, 0, 0}},  // +y
      {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},  // -y
      {{0, 0, n}, {1, 0, 0}, {0, 1, 0}},  // +z
      {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},  // -z
  }};
  for (const Face& face : cube_faces) {
    const auto at = [&](int i, int j) {
      return vertex({face.origin[0] + i * face.u[0] + j * face.v[0],
                     face.origin[1] + i * face.u[1] + j * face.v[1],
                     face.origin[2] + i * face.u[2] + j * face.v[2]});
    };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        detail::add_quad(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  }
  return mesh;
}

}  // namespace isoremesh::shapes
