// Surfaces of revolution around the z axis sampled on regular angle grids: the torus, the open
// cylinder and the capped cylinder (flat caps meeting the side in two circular creases).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>
#include <vector>

#include "isoremesh/shapes.h"
#include "shapes/builder.h"

namespace isoremesh::shapes {
namespace {

using detail::add_quad;
using detail::require;
using detail::to_index;

double angle(int i, int n) {
  return 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
}

void check_cylinder(std::string_view shape, double radius, double height, int segments, int rings) {
  require(radius > 0.0 && std::isfinite(radius), shape,
          fmt::format("radius must be positive, got {}", radius));
  require(height > 0.0 && std::isfinite(height), shape,
          fmt::format("height must be positive, got {}", height));
  require(segments >= 3 && segments <= 1'000'000, shape,
          fmt::format("segments must be in [3, 1000000], got {}", segments));
  require(rings >= 1 && rings <= 1'000'000, shape,
          fmt::format("rings must be in [1, 1000000], got {}", rings));
  require(static_cast<double>(segments) * (rings + 1) < 1e9, shape, "too many vertices");
}

// The side: rings + 1 circles of `segments` vertices from z = -height/2 up; vertex (i, j) is
// i-th around, j-th circle. The quad (i, j), (i+1, j), (i+1, j+1), (i, j+1) is counter-clockwise
// seen from outside because d/dθ × d/dz points away from the axis.
void add_side(TriangleMesh& mesh, double radius, double height, int segments, int rings) {
  const Index base = static_cast<Index>(mesh.positions.size());
  for (int j = 0; j <= rings; ++j) {
    const double z = -0.5 * height + height * static_cast<double>(j) / static_cast<double>(rings);
    for (int i = 0; i < segments; ++i)
      mesh.positions.push_back(
          {radius * std::cos(angle(i, segments)), radius * std::sin(angle(i, segments)), z});
  }
  const auto id = [&](int i, int j) { return base + to_index(j * segments + i % segments); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) add_quad(mesh, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
}

// A flat cap at height z closing the side's circle whose vertices start at index rim: a centre
// vertex and cap_rings - 1 inner circles of `segments` vertices; normal +z when top, else -z.
// circle[c] is the first vertex of circle c, c = 0 the rim.
void add_cap(TriangleMesh& mesh, Index rim, double radius, double z, int segments, int cap_rings, bool top) {
  std::vector<Index> circle{rim};
  for (int c = 1; c < cap_rings; ++c) {
    circle.push_back(static_cast<Index>(mesh.positions.size()));
    const double rc = radius * static_cast<double>(cap_rings - c) / static_cast<double>(cap_rings);
    for (int i = 0; i < segments; ++i)
      mesh.positions.push_back({rc * std::cos(angle(i, segments)), rc * std::sin(angle(i, segments)), z});
  }
  const Index centre = static_cast<Index>(mesh.positions.size());
  mesh.positions.push_back({0.0, 0.0, z});
  const auto id = [&](int c, int i) { return circle[static_cast<std::size_t>(c)] + to_index(i % segments); };
  for (int c = 0; c + 1 < cap_rings; ++c) {
    for (int i = 0; i < segments; ++i) {
      // Outer circle c, inner circle c + 1; increasing angle is counter-clockwise seen from +z.
      if (top)
        add_quad(mesh, id(c, i), id(c, i + 1), id(c + 1, i + 1), id(c + 1, i));
      else
        add_quad(mesh, id(c, i + 1), id(c, i), id(c + 1, i), id(c + 1, i + 1));
    }
  }
  const int last = cap_rings - 1;
  for (int i = 0; i < segments; ++i) {
    if (top)
      mesh.faces.push_back({id(last, i), id(last, i + 1), centre});
    else
      mesh.faces.push_back({id(last, i + 1), id(last, i), centre});
  }
}

}  // namespace

TriangleMesh uv_torus(double major_radius, double minor_radius, int nu, int nv) {
  require(minor_radius > 0.0 && major_radius > minor_radius && std::isfinite(major_radius), "uv_torus",
          fmt::format("radii must satisfy R > r > 0, got R = {}, r = {}", major_radius, minor_radius));
  require(nu >= 3 && nv >= 3 && static_cast<double>(nu) * nv < 1e9, "uv_torus",
          fmt::format("nu and nv must be >= 3 (and nu·nv < 1e9), got {} and {}", nu, nv));
  TriangleMesh mesh;
  mesh.positions.reserve(static_cast<std::size_t>(nu) * static_cast<std::size_t>(nv));
  for (int j = 0; j < nv; ++j) {
    const double v = angle(j, nv);
    const double rho = major_radius + minor_radius * std::cos(v);
    for (int i = 0; i < nu; ++i)
      mesh.positions.push_back(
          {rho * std::cos(angle(i, nu)), rho * std::sin(angle(i, nu)), minor_radius * std::sin(v)});
  }
  // d/du × d/dv points outwards (at u = v = 0 it is +x), so this quad order is counter-clockwise.
  const auto id = [&](int i, int j) { return to_index((j % nv) * nu + i % nu); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) add_quad(mesh, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  return mesh;
}

TriangleMesh open_cylinder(double radius, double height, int segments, int rings) {
  check_cylinder("open_cylinder", radius, height, segments, rings);
  TriangleMesh mesh;
  add_side(mesh, radius, height, segments, rings);
  return mesh;
}

TriangleMesh capped_cylinder(double radius, double height, int segments, int rings, int cap_rings) {
  check_cylinder("capped_cylinder", radius, height, segments, rings);
  require(cap_rings >= 0 && cap_rings <= 1'000'000, "capped_cylinder",
          fmt::format("cap_rings must be in [0, 1000000], got {}", cap_rings));
  if (cap_rings == 0) {
    // Radial steps about as long as the side's arcs: radius / cap_rings ≈ 2π·radius / segments.
    cap_rings =
        std::max(1, static_cast<int>(std::lround(static_cast<double>(segments) / (2.0 * std::numbers::pi))));
  }
  TriangleMesh mesh;
  add_side(mesh, radius, height, segments, rings);
  add_cap(mesh, 0, radius, -0.5 * height, segments, cap_rings, false);
  add_cap(mesh, to_index(rings * segments), radius, 0.5 * height, segments, cap_rings, true);
  return mesh;
}

}  // namespace isoremesh::shapes
