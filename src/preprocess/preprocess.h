// Pre-processing (paper §3.1): the reference mesh R is built from the validated input, given
// angle-weighted pseudo-normals, and its faces and vertices reordered for locality (Tipsify).
// R is read-only for every later stage.
#pragma once

#include "isoremesh/density.h"
#include "mesh/reference_mesh.h"
#include "preprocess/features.h"
#include "preprocess/slicing.h"

namespace isoremesh {

struct PreprocessOptions {
  bool reorder = true;          //!< Tipsify face order + first-appearance vertex order
  unsigned tipsify_cache = 24;  //!< FIFO cache size of Tipsify (ALGORITHM.md §4; [A] uses 24)
  FeatureOptions features;      //!< crease detection and user edges (vertex ids of the input)
  DensityOptions density;       //!< the density field (§3.1); user values per vertex of the input
  //! Mesh slicing (ALGORITHM.md §11), off unless slice.spacing > 0: after feature extraction and
  //! the density on the input, before normals and reordering; the sliced mesh becomes R.
  SliceOptions slice;
  //! 1: one thread; otherwise the vertex normals are computed on a second thread while the rest
  //! runs (the result does not depend on it).
  int threads = 1;
};

//! Angle-weighted pseudo-normals [Thürmer & Wüthrich 98], ALGORITHM.md §1.
void compute_vertex_normals(ReferenceMesh& reference);
//! The same into `normals`, with the work arrays given: all of num_vertices() elements, `sum`
//! and `fallback` zero. Allocates nothing (for a second thread, whose own heap would be fresh
//! pages) and writes nothing but the three arrays.
void compute_vertex_normals(const ReferenceMesh& reference, std::vector<Vec3>& sum,
                            std::vector<Vec3>& fallback, std::vector<Vec3>& normals);

//! Tipsify [Sander, Nehab, Barczak 07] face order, then vertices renumbered by first
//! appearance in that order (unreferenced vertices last). Returns the face order applied.
std::vector<Index> reorder_for_locality(ReferenceMesh& reference, unsigned cache_size = 24);

//! The vertex order by first appearance along the Tipsify order of `faces` (unreferenced
//! vertices last): new vertex k = old vertex order[k]. Used for E before relaxation (§5).
std::vector<Index> locality_vertex_order(const std::vector<Triangle>& faces, Index num_vertices,
                                         unsigned cache_size = 24);

//! The whole pre-processing stage for a validated input mesh. `slice_stats`, if given, receives
//! what slicing did (left untouched when slicing is off). `validated_across`, if not empty, is
//! the adjacency validate_mesh returned for `input` (ReferenceMesh::build).
ReferenceMesh preprocess(const TriangleMesh& input, const PreprocessOptions& options = {},
                         std::string_view name = "input", SliceStats* slice_stats = nullptr,
                         std::vector<Index> validated_across = {});

}  // namespace isoremesh
