// Internal to the library: validation hands the face-edge adjacency it builds to the reference
// mesh, which would otherwise group the same edges again.
#pragma once

#include <string_view>
#include <vector>

#include "isoremesh/mesh.h"
#include "isoremesh/validate.h"

namespace isoremesh {

//! validate_mesh, which on success also returns in `across` the face-edge adjacency of the
//! (possibly renumbered) mesh: across[3f + i] is the face edge 3g + j on the other side of local
//! edge i of face f (from corner i to corner i + 1), or kInvalidIndex on the boundary; exactly
//! ReferenceMesh::across of the validated mesh.
ValidationReport validate_mesh(TriangleMesh& mesh, std::string_view name, const ValidationOptions& options,
                               std::vector<Index>& across);

}  // namespace isoremesh
