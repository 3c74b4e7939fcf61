// Test shapes and helpers shared by the error-snap and gap-repair tests: a unit icosphere (input edges about
// 0.08) with six cones along ±x, ±y, ±z, 0.25 high and 0.25 rad wide at the base. Output edges at 600
// vertices are about 0.15, and uniform relaxation rounds the cone tips off.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "isoremesh/mesh.h"
#include "isoremesh/shapes.h"
#include "mesh/evolving_mesh.h"
#include "mesh/reference_mesh.h"
#include "relax/lloyd.h"
#include "resample/resample.h"

namespace isoremesh::test {

constexpr double kSpikeHeight = 0.25;  // in radii of the sphere
constexpr double kSpikeRadius = 0.25;  // base radius, in radians

//! The unit icosphere with six cones along ±x, ±y, ±z, kSpikeRadius rad wide at the base and
//! |height| high: outwards (spikes) for height > 0, inwards (pits) for height < 0.
inline TriangleMesh coned_sphere(double height) {
  TriangleMesh mesh = shapes::icosphere(4);
  const Vec3 directions[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const double sign = height < 0.0 ? -1.0 : 1.0;
  for (Vec3& p : mesh.positions) {
    double lift = 0.0;
    for (const Vec3& d : directions) {
      const double angle = std::acos(std::clamp(dot(p, d) / norm(p), -1.0, 1.0));
      lift = std::max(lift, std::abs(height) * (1.0 - angle / kSpikeRadius));
    }
    p = (1.0 + sign * lift) * p;
  }
  return mesh;
}

inline TriangleMesh spiky_sphere() { return coned_sphere(kSpikeHeight); }

//! Every live vertex of e free to move.
inline std::vector<std::uint8_t> all_free(const EvolvingMesh& e) {
  std::vector<std::uint8_t> free(e.mesh.vertices_size(), 0);
  for (Index v = 0; v < e.mesh.vertices_size(); ++v)
    free[v] = !e.mesh.is_deleted_vertex(v) && !e.mesh.is_isolated(v) ? 1 : 0;
  return free;
}

//! R resampled to n vertices and relaxed with the library's RelaxOptions defaults (no pins, snap
//! or gap repair) on one thread.
inline EvolvingMesh relaxed_mesh(const ReferenceMesh& reference, Index n) {
  ResampleOptions resample_options;
  resample_options.target_vertices = n;
  EvolvingMesh mesh = resample(reference, resample_options);
  RelaxOptions relax_options;
  relax_options.threads = 1;
  relax(mesh, reference, relax_options);
  return mesh;
}

}  // namespace isoremesh::test
