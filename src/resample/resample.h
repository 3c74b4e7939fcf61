// The resampling stage (paper §4): an exact vertex budget distributed over R's surface and
// feature skeleton, meshed by a mutual tessellation of old and new vertices, from which the old
// vertices are deleted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "isoremesh/remesh.h"
#include "mesh/evolving_mesh.h"
#include "resample/mutual_tessellation.h"

namespace isoremesh {

struct ResampleOptions {
  std::size_t target_vertices = 0;
  std::uint64_t seed = 1;
  bool sqrt_feature_density = true;  //!< ALGORITHM.md §5 [R]: sqrt(d) along features
  //! Feature lines are sampled densely enough that their chords stay within this fraction of
  //! the bounding-box diagonal of the input's feature polylines (0: the paper's uniform spacing).
  double feature_chord_tolerance = 0.0;
  //! Per backbone of R.skeleton: apply the chord tolerance only to those with a nonzero entry;
  //! empty: to all.
  std::vector<std::uint8_t> feature_chord_backbones;
  //! Draws the surface samples of a face (MutualTessellationOptions::sampler); empty: the
  //! tessellation's default for R.density.
  BarycentricSampler sampler;
};

//! Builds the initial mesh E with exactly target_vertices vertices and R's topology; every
//! vertex carries its surface point on R; E's feature edges follow R's skeleton. Throws
//! InvalidOptions if the budget cannot carry R's topology or corners, RemeshFailure if the
//! budget cannot be met exactly.
EvolvingMesh resample(const ReferenceMesh& reference, const ResampleOptions& options,
                      ResampleReport* report = nullptr);

//! Builds E from a mutual tessellation: R's vertices (flagged kVertexOld, identity surface
//! points) followed by its new points. Edge samples are flagged kVertexFeature, and the E edges
//! along R's feature edges are tagged as feature edges.
EvolvingMesh make_evolving_mesh(const ReferenceMesh& reference, const MutualTessellation& tessellation,
                                const EdgeSamples& edge_samples = {});

}  // namespace isoremesh
