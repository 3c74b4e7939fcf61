// Icosphere: the regular icosahedron, each face split into four by edge midpoints k times, the
// new vertices projected onto the sphere (Loop-style 1-to-4 refinement without smoothing).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "isoremesh/shapes.h"
#include "shapes/builder.h"

namespace isoremesh::shapes {

TriangleMesh icosphere(int subdivisions, double radius) {
  detail::require(subdivisions >= 0 && subdivisions <= 10, "icosphere",
                  fmt::format("subdivisions must be in [0, 10], got {}", subdivisions));
  detail::require(radius > 0.0 && std::isfinite(radius), "icosphere",
                  fmt::format("radius must be positive, got {}", radius));

  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh mesh;
  mesh.positions = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  mesh.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : mesh.positions) p = normalized(p);

  for (int level = 0; level < subdivisions; ++level) {
    std::unordered_map<std::uint64_t, Index> midpoint;  // edge (lo, hi) -> new vertex
    midpoint.reserve(mesh.faces.size() * 3 / 2);
    const auto mid = [&](Index a, Index b) {
      const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      const auto [it, inserted] = midpoint.try_emplace(key, static_cast<Index>(mesh.positions.size()));
      if (inserted) mesh.positions.push_back(normalized(mesh.positions[a] + mesh.positions[b]));
      return it->second;
    };
    std::vector<Triangle> refined;
    refined.reserve(mesh.faces.size() * 4);
    for (const auto& [a, b, c] : mesh.faces) {
      const Index ab = mid(a, b);
      const Index bc = mid(b, c);
      const Index ca = mid(c, a);
      refined.push_back({a, ab, ca});
      refined.push_back({b, bc, ab});
      refined.push_back({c, ca, bc});
      refined.push_back({ab, bc, ca});
    }
    mesh.faces = std::move(refined);
  }
  for (auto& p : mesh.positions) p *= radius;
  return mesh;
}

}  // namespace isoremesh::shapes
