// The mutual tessellation of the original and the new vertices [Turk 1992] (paper §4.4,
// ALGORITHM.md §8.1–§8.2): every reference triangle is replaced by the local Delaunay
// triangulation of its samples (and of the feature samples on its edges), all assembled into one
// triangle soup over (original vertices + new samples).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "isoremesh/mesh.h"
#include "mesh/reference_mesh.h"
#include "resample/local_delaunay.h"
#include "resample/partition.h"

namespace isoremesh {

//! Samples on the edges of R (feature samples, §7/§8.2), each edge given once, on its canonical
//! side: face edge fe = 3f+i is canonical if it is a boundary edge or fe < R.across[fe].
//! CSR layout: the parameters of face edge fe are t[offsets[fe] .. offsets[fe+1]), measured from
//! corner i of f, strictly increasing in (0,1). offsets has 3F+1 entries, or is empty (no edge
//! samples at all).
struct EdgeSamples {
  std::vector<std::size_t> offsets;
  std::vector<double> t;
  [[nodiscard]] bool empty() const { return t.empty(); }
};

struct MutualTessellation {
  std::size_t num_old_vertices = 0;  //!< = R.num_vertices(); ids 0..n-1 are R's vertices
  //! New vertex k has id num_old_vertices + k. The first num_edge_points are the edge samples,
  //! in EdgeSamples::t order (surface point on the canonical face, weight 1−t and t at the edge's
  //! corners, 0 at the third); then the surface samples, by face in R's order.
  std::vector<SurfacePoint> new_points;
  std::size_t num_edge_points = 0;
  //! All faces, counter-clockwise like the reference faces they lie in. Faces of R without
  //! samples appear unchanged.
  std::vector<Triangle> triangles;
  std::vector<Index> triangle_face;  //!< per triangle: the reference face it lies in

  [[nodiscard]] std::size_t num_vertices() const { return num_old_vertices + new_points.size(); }
};

struct MutualTessellationOptions {
  std::uint64_t seed = 1;
  LocalDelaunayOptions local;  //!< ε-check schedule and in-circle tolerance
  //! Empty: per face, uniform_barycentric where the three corner densities are equal (§6.2),
  //! else linear_density_barycentric (§6.3), as the paper distinguishes the two cases.
  BarycentricSampler sampler;
};

//! Counts samples per face (triangle_sample_counts of `budget`), inserts edge samples and draws the
//! surface samples face by face in R's order from one Rng seeded with options.seed
//! (deterministic), and assembles the soup. An edge sample shared by two faces (an interior
//! crease) maps to one global vertex in both.
//! \throw InvalidInput if edge_samples is malformed (size, order, or parameters on a
//! non-canonical face edge). \throw RemeshFailure if a sample cannot be placed.
MutualTessellation build_mutual_tessellation(const ReferenceMesh& R, const ComponentBudget& budget,
                                             const EdgeSamples& edge_samples,
                                             const MutualTessellationOptions& options);

//! The default pipeline step: partition_budget(R, total_samples) (no features), no edge samples,
//! uniform samples seeded by `seed`.
MutualTessellation build_mutual_tessellation(const ReferenceMesh& R, std::size_t total_samples,
                                             std::uint64_t seed);

}  // namespace isoremesh
