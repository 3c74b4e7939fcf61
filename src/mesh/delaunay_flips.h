// Global (constrained) Delaunay restoration by edge flips in 3D (paper §4.4, ALGORITHM.md §8.3):
// flip an interior, non-feature edge when the two angles opposite to it sum to more than
// pi + tolerance and the flip creates no duplicate edge. Used by resampling and relaxation.
#pragma once

#include <cstddef>
#include <vector>

#include "mesh/halfedge_mesh.h"

namespace isoremesh {

struct FlipOptions {
  double tolerance = 1e-12;  //!< radians above pi before an edge counts as non-Delaunay
  int max_sweeps = 100;      //!< the 3D angle rule has no global potential: cap the work
};

//! Restores the Delaunay property on the whole mesh; returns the number of flips. Feature edges
//! (mesh.is_feature_edge) and boundary edges are never flipped; no flip folds a triangle
//! (the flipped quad must not be reflex on the flip side in the 3D sense described in the .cpp).
std::size_t restore_delaunay(HalfedgeMesh& mesh, const std::vector<Vec3>& positions,
                             const FlipOptions& options = {});

}  // namespace isoremesh
