// Delaunay restoration between Lloyd iterations (ALGORITHM.md §9 "restore local Delaunay", §13
// "Flips between passes"): the same flip rule and guards as restore_delaunay() of the mesh
// stage, but the non-Delaunay edges are found in a parallel pass over the edges, so that the
// serial part only touches the few edges that actually flip.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/halfedge_mesh.h"
#include "relax/worker_pool.h"

namespace isoremesh::relaxation {

//! Reusable storage for restore_delaunay_parallel (sized on first use).
struct FlipScratch {
  std::vector<std::uint8_t> queued;
  std::vector<std::vector<Index>> candidates;  //!< per task
};

//! Flips interior, non-feature edges whose opposite angles sum to more than π + tolerance
//! (1e-12 rad, as restore_delaunay's default) until none is left or 100 flips per edge were
//! made; a flip must not create a duplicate edge or fold the quad. Returns the number of flips;
//! if `flipped` is given, the flipped half-edges (each now joining the former opposite
//! vertices) are appended in order. The result depends only on the mesh and positions.
std::size_t restore_delaunay_parallel(HalfedgeMesh& mesh, const std::vector<Vec3>& positions,
                                      WorkerPool& pool, FlipScratch& scratch,
                                      std::vector<Index>* flipped = nullptr);

}  // namespace isoremesh::relaxation
