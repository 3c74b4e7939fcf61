// A test shape shared by the error-snap tests: a unit icosphere (input edges about 0.08) with six
// cones along ±x, ±y, ±z, 0.25 high and 0.25 rad wide at the base. Output edges at 600 vertices
// are about 0.15, and uniform relaxation rounds the cone tips off.
#pragma once

#include <algorithm>
#include <cmath>

#include "isoremesh/mesh.h"
#include "isoremesh/shapes.h"

namespace isoremesh::test {

constexpr double kSpikeHeight = 0.25;  // in radii of the sphere
constexpr double kSpikeRadius = 0.25;  // base radius, in radians

inline TriangleMesh spiky_sphere() {
  TriangleMesh mesh = shapes::icosphere(4);
  const Vec3 directions[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (Vec3& p : mesh.positions) {
    double lift = 0.0;
    for (const Vec3& d : directions) {
      const double angle = std::acos(std::clamp(dot(p, d) / norm(p), -1.0, 1.0));
      lift = std::max(lift, kSpikeHeight * (1.0 - angle / kSpikeRadius));
    }
    p = (1.0 + lift) * p;
  }
  return mesh;
}

}  // namespace isoremesh::test
