// A test shape for worst cases at fans of high valence: two flat cones (height 0.3) on one unit
// rim of `rim` vertices, each fanned from its apex. Vertex 0 is the first apex, so that it is the
// smallest vertex of its `rim` faces; each face lists it last (matching a face back needs its
// rotation). The rim is a crease at 147°.
#pragma once

#include <cmath>
#include <numbers>

#include "isoremesh/mesh.h"

namespace isoremesh::test {

inline TriangleMesh fanned_double_cone(Index rim) {
  TriangleMesh cones;
  cones.positions.push_back({0.0, 0.0, 0.3});
  for (Index i = 0; i < rim; ++i) {
    const double a = 2.0 * std::numbers::pi * i / rim;
    cones.positions.push_back({std::cos(a), std::sin(a), 0.0});
  }
  cones.positions.push_back({0.0, 0.0, -0.3});
  for (Index i = 0; i < rim; ++i) {
    const Index u = 1 + i, w = 1 + (i + 1) % rim;
    cones.faces.push_back({u, w, 0});
    cones.faces.push_back({rim + 1, w, u});
  }
  return cones;
}

}  // namespace isoremesh::test
