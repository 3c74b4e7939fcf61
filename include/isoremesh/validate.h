//! \file validate.h
//! Input validation before any remeshing work: the mesh must be a non-empty, finite, edge- and
//! vertex-manifold, consistently oriented triangle mesh without degenerate or duplicate faces.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh {

struct ValidationOptions {
  //! Remove vertices no face uses (with a warning) instead of rejecting the mesh.
  bool drop_unreferenced_vertices = true;
};

struct ValidationReport {
  //! Problems that do not stop remeshing (dropped vertices, coincident vertex positions).
  std::vector<std::string> warnings;
  std::size_t dropped_vertices = 0;
};

//! Checks, in this order: empty mesh, vertex property sizes, out-of-range indices, non-finite
//! coordinates (of referenced vertices), degenerate faces (repeated index or zero area up to
//! rounding), duplicate faces, non-manifold edges, non-manifold vertices, non-orientable
//! components, inconsistent orientation, unreferenced vertices. Runs in O(n log n).
//! If drop_unreferenced_vertices is set, unreferenced vertices are removed (faces and
//! vertex_properties remapped, order otherwise kept) and reported as a warning.
//! \throw InvalidInput on the first problem class found, as "<name>: <problem>", naming the first
//!        few offending elements (in the input's indices) and their count.
ValidationReport validate_mesh(TriangleMesh& mesh, std::string_view name,
                               const ValidationOptions& options = {});

}  // namespace isoremesh
