// Flat open surfaces in the z = 0 plane: square plates with round holes (open surfaces with
// several boundary loops) and a deliberately badly shaped square of needles and slivers.
#include <fmt/core.h>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "isoremesh/shapes.h"
#include "shapes/builder.h"

namespace isoremesh::shapes {
namespace {

using detail::add_quad;
using detail::require;
using detail::to_index;

// A row of `cells` square cells of side `size`, centred at the origin, each side cut into m
// edges. Each cell has a round hole of radius hole·size (hole = 0: no hole). The hole's rim and
// the cell's square are joined by radial lines through the square's boundary vertices, filled
// with layers of quads. Boundary vertices live on an integer lattice so neighbouring cells share
// them exactly.
TriangleMesh plate(int cells, int m, double hole, double size) {
  TriangleMesh mesh;
  std::map<std::pair<int, int>, Index> lattice;
  const auto to_point = [&](int gx, int gy) {
    return Vec3{(static_cast<double>(gx) / m - 0.5 * cells) * size,
                (static_cast<double>(gy) / m - 0.5) * size, 0.0};
  };
  const auto lattice_vertex = [&](int gx, int gy) {
    const auto [it, inserted] = lattice.try_emplace({gx, gy}, static_cast<Index>(mesh.positions.size()));
    if (inserted) mesh.positions.push_back(to_point(gx, gy));
    return it->second;
  };

  if (hole == 0.0) {
    for (int gy = 0; gy < m; ++gy)
      for (int gx = 0; gx < cells * m; ++gx)
        add_quad(mesh, lattice_vertex(gx, gy), lattice_vertex(gx + 1, gy), lattice_vertex(gx + 1, gy + 1),
                 lattice_vertex(gx, gy + 1));
    return mesh;
  }

  const int layers = std::max(1, static_cast<int>(std::lround((0.5 - hole) * m)));
  const int around = 4 * m;
  for (int c = 0; c < cells; ++c) {
    // The square's boundary, counter-clockwise from the lower left corner.
    std::vector<std::pair<int, int>> square;
    square.reserve(static_cast<std::size_t>(around));
    for (int i = 0; i < m; ++i) square.emplace_back(c * m + i, 0);
    for (int i = 0; i < m; ++i) square.emplace_back((c + 1) * m, i);
    for (int i = 0; i < m; ++i) square.emplace_back((c + 1) * m - i, m);
    for (int i = 0; i < m; ++i) square.emplace_back(c * m, m - i);

    const Vec3 centre = (to_point(c * m, 0) + to_point((c + 1) * m, m)) / 2.0;
    // ring[l][k]: vertex k around on layer l, layer 0 the hole's rim, layer `layers` the square.
    std::vector<std::vector<Index>> ring(static_cast<std::size_t>(layers) + 1);
    for (int k = 0; k < around; ++k) {
      const auto [gx, gy] = square[static_cast<std::size_t>(k)];
      const Vec3 outer = to_point(gx, gy);
      const Vec3 inner = centre + hole * size * normalized(outer - centre);
      for (int l = 0; l < layers; ++l) {
        ring[static_cast<std::size_t>(l)].push_back(static_cast<Index>(mesh.positions.size()));
        mesh.positions.push_back(inner + (static_cast<double>(l) / layers) * (outer - inner));
      }
      ring[static_cast<std::size_t>(layers)].push_back(lattice_vertex(gx, gy));
    }
    const auto id = [&](int l, int k) {
      return ring[static_cast<std::size_t>(l)][static_cast<std::size_t>(k % around)];
    };
    // Outwards then counter-clockwise is counter-clockwise seen from +z.
    for (int l = 0; l < layers; ++l)
      for (int k = 0; k < around; ++k) add_quad(mesh, id(l, k), id(l + 1, k), id(l + 1, k + 1), id(l, k + 1));
  }
  return mesh;
}

}  // namespace

TriangleMesh disk_with_holes(int holes, int resolution) {
  require(holes >= 0 && holes <= 64, "disk_with_holes",
          fmt::format("holes must be in [0, 64], got {}", holes));
  require(resolution >= 4 && resolution <= 1000, "disk_with_holes",
          fmt::format("resolution must be in [4, 1000], got {}", resolution));
  return plate(std::max(holes, 1), resolution, holes == 0 ? 0.0 : 0.25, 1.0);
}

TriangleMesh plane_with_hole(double size, double hole_radius, int resolution) {
  require(size > 0.0 && std::isfinite(size), "plane_with_hole",
          fmt::format("size must be positive, got {}", size));
  require(hole_radius > 0.0 && hole_radius < 0.45 * size, "plane_with_hole",
          fmt::format("hole_radius must be in (0, 0.45·size), got {} for size {}", hole_radius, size));
  require(resolution >= 4 && resolution <= 1000, "plane_with_hole",
          fmt::format("resolution must be in [4, 1000], got {}", resolution));
  return plate(1, resolution, hole_radius / size, size);
}

TriangleMesh skinny_plane(int needles, double size) {
  require(needles >= 2 && needles <= 100'000, "skinny_plane",
          fmt::format("needles must be in [2, 100000], got {}", needles));
  require(size > 0.0 && std::isfinite(size), "skinny_plane",
          fmt::format("size must be positive, got {}", size));
  const int n = needles;
  TriangleMesh mesh;
  // Bottom edge b_i = (i/n, 0), middle line m_i = (i/n, 1/2), then the apex and two top corners.
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i <= n; ++i) mesh.positions.push_back({size * i / n, 0.5 * size * row, 0.0});
  const Index apex = static_cast<Index>(mesh.positions.size());
  mesh.positions.push_back({0.5 * size, size, 0.0});
  mesh.positions.push_back({0.0, size, 0.0});
  mesh.positions.push_back({size, size, 0.0});
  const auto bottom = [&](int i) { return to_index(i); };
  const auto middle = [&](int i) { return to_index(n + 1 + i); };
  for (int i = 0; i < n; ++i) {
    // Needles: 1/n wide, 1/2 tall; always the same diagonal so they do not pair into squares.
    mesh.faces.push_back({bottom(i), bottom(i + 1), middle(i + 1)});
    mesh.faces.push_back({bottom(i), middle(i + 1), middle(i)});
    // Slivers: the fan from the apex over the middle line.
    mesh.faces.push_back({middle(i), middle(i + 1), apex});
  }
  mesh.faces.push_back({middle(0), apex, apex + 1});
  mesh.faces.push_back({middle(n), apex + 2, apex});
  return mesh;
}

}  // namespace isoremesh::shapes
