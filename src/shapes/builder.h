// Small helpers shared by the procedural shapes: parameter checks and quad splitting.
#pragma once

#include <string_view>

#include "isoremesh/mesh.h"

namespace isoremesh::shapes::detail {

//! Throws InvalidOptions("<shape>: <what>") unless ok.
void require(bool ok, std::string_view shape, std::string_view what);

//! Appends the quad a, b, c, d (counter-clockwise seen from outside) as two triangles split
//! along its shorter diagonal, which keeps the larger minimum angle on skewed quads.
void add_quad(TriangleMesh& mesh, Index a, Index b, Index c, Index d);

inline Index to_index(int i) { return static_cast<Index>(i); }

}  // namespace isoremesh::shapes::detail
