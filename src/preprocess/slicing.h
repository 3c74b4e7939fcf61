// Mesh slicing for CAD tessellations (paper §5, "a simple mesh slicing procedure with a regular
// grid" [Botsch & Kobbelt 2001]; ALGORITHM.md §11, "lazy slicing"): the planes x_a = o_a + i·g of
// a regular grid cut the edges of R, and each face is re-triangulated with the cut points on its
// edges, so that long skinny triangles become strips of short ones and the BFS patches of
// relocation come out round. No vertex is created off an original edge and every new face lies
// inside its original face, so the surface is unchanged (to round-off).
//
// Robustness: an edge is cut only where the signs of the vertex–plane distances differ and both
// distances exceed τ; cut points closer than τ to each other or to an edge end are merged. The
// re-triangulation of a face (a triangle with points on its sides) decides validity
// combinatorially — three points make a proper triangle unless they lie on one side — so no face
// is degenerate or inverted whatever the round-off; the flattened geometry only chooses among
// valid triangulations (Delaunay by Lawson flips).
#pragma once

#include <cstddef>

#include "mesh/reference_mesh.h"

namespace isoremesh {

struct SliceOptions {
  double spacing = 0.0;     //!< grid spacing g (absolute); <= 0: no slicing
  double tolerance = 1e-6;  //!< τ, relative to R's bounding-box diagonal
  //! Edges shorter than this multiple of the spacing are not cut [R]. 0 (the default) cuts every
  //! edge a plane crosses, as in ALGORITHM.md §11; 1 leaves the short edges of already fine
  //! regions alone, but measured worse on the CAD meshes (more patch failures, worse minimum
  //! angles on couplingdown), see the README.
  double min_cut_length = 0.0;
};

struct SliceStats {
  double spacing = 0.0;  //!< the absolute grid spacing used
  std::size_t faces_before = 0;
  std::size_t faces_after = 0;
  std::size_t vertices_before = 0;
  std::size_t vertices_after = 0;
  std::size_t edges_cut = 0;  //!< edges of R that received at least one cut point
  double seconds = 0.0;       //!< wall time of slice_mesh
};

//! The grid spacing for a vertex budget: g = relative·h with h = sqrt(2A / (√3·n)), the edge
//! length of n vertices in equilateral triangles (2n faces) covering area A.
double slice_spacing_for_budget(double area, std::size_t vertices, double relative);

//! Slices R (built, features tagged, density set) with the planes of all three axes; the grid is
//! centred on R's bounding box. The result carries, for every face, the feature flags of the
//! original edges its sides lie on (sub-edges of a feature edge stay features), the density
//! interpolated linearly along the cut edges, input_face of its original face and
//! input_corner_bary (the barycentric coordinates of its corners in that input face), and
//! input_vertex (kInvalidIndex for the new vertices). Original vertices keep their indices and
//! bit-identical positions; new vertices follow. The bounding-box diagonal is R's. Vertex
//! normals and the skeleton are left to the caller. With spacing <= 0, returns a copy of R.
ReferenceMesh slice_mesh(const ReferenceMesh& reference, const SliceOptions& options,
                         SliceStats* stats = nullptr);

}  // namespace isoremesh
