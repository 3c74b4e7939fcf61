// Deleting the original vertices from the mutual tessellation (paper §4.4; ALGORITHM.md §8.4,
// §8.5): each vertex is removed with its faces and the hole re-triangulated directly in 3D by
// recursive loop splitting (Schroeder, Zarge, Lorensen 1992), never creating an edge that
// already exists, which preserves the topology. Then the exact vertex budget is restored.
#pragma once

#include <cstddef>

#include "mesh/evolving_mesh.h"
#include "mesh/rng.h"

namespace isoremesh {

struct RemovalStats {
  std::size_t removed = 0;
  std::size_t kept = 0;  //!< old vertices that could not be deleted (they stay as ordinary vertices)
};

//! Removes vertex v of E and re-triangulates its hole. Refuses (returns false, E unchanged)
//! corners (feature valence 1 or >= 3), vertices with too few faces, and holes that cannot be
//! split without creating an existing edge. A vertex inside a feature chain (feature valence 2)
//! is removed with the forced first split between its two feature neighbours, whose new edge
//! becomes the feature edge. `normal` is the plane normal for the splits (zero: average of the
//! area-weighted face normals around v).
bool remove_vertex(EvolvingMesh& mesh, Index v, const Vec3& normal = {});

//! Removes every vertex flagged kVertexOld and not kVertexKeep, in index order, then retries
//! the failures once (their neighbourhoods have changed) with the reference normal.
RemovalStats remove_old_vertices(EvolvingMesh& mesh, const ReferenceMesh& reference);

//! Exact-budget fix-up (§8.5): while E has more than `budget` vertices, deletes random interior
//! vertices that are neither old nor on a feature (bounded attempts). Returns the number of
//! vertices removed.
std::size_t enforce_budget(EvolvingMesh& mesh, std::size_t budget, Rng& rng);

}  // namespace isoremesh
