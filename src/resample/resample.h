// The resampling stage (paper §4): an exact vertex budget distributed over R, meshed by a
// mutual tessellation of old and new vertices, from which the old vertices are deleted.
#pragma once

#include <cstddef>
#include <cstdint>

#include "isoremesh/remesh.h"
#include "mesh/evolving_mesh.h"

namespace isoremesh {

struct ResampleOptions {
  std::size_t target_vertices = 0;
  std::uint64_t seed = 1;
};

//! Builds the initial mesh E with exactly target_vertices vertices and R's topology; every
//! vertex carries its surface point on R. Throws InvalidOptions if the budget cannot carry R's
//! topology, RemeshFailure if the budget cannot be met exactly.
EvolvingMesh resample(const ReferenceMesh& reference, const ResampleOptions& options, ResampleReport* report = nullptr);

//! Builds E from a triangle soup over R's vertices (ids 0..#V(R)-1, flagged kVertexOld with
//! identity surface points) followed by the given new points. Edges of E on R's boundary are
//! tagged as feature edges.
EvolvingMesh make_evolving_mesh(const ReferenceMesh& reference, const std::vector<SurfacePoint>& new_points,
                                const std::vector<Triangle>& triangles);

}  // namespace isoremesh
