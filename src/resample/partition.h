// Sample partitioning (paper §4.1, ALGORITHM.md §5 and §4 pitfall): the vertex budget S is first
// split among the connected components of R by largest-remainder rounding of their expected
// sample counts, lifted to each component's topological minimum (§8.4 "budget versus topology"),
// and then split inside each component between the surface and the feature skeleton
// [AdVDI03-style hexagonal sampling formula, §5].
#pragma once

#include <cstddef>
#include <vector>

#include "isoremesh/mesh.h"
#include "mesh/reference_mesh.h"

namespace isoremesh {

//! The mass of face f (ALGORITHM §3.5): D_T = area·(d0+d1+d2)/3; 0 for R.sample_free faces.
inline double face_mass(const ReferenceMesh& R, Index f) {
  const Triangle& t = R.faces[f];
  if (!R.sample_free.empty() && R.sample_free[f]) return 0.0;
  return R.face_areas[f] * ((R.density[t[0]] + R.density[t[1]] + R.density[t[2]]) / 3.0);
}

//! How one component's samples are split between the surface and the feature skeleton.
struct SurfaceFeatureSplit {
  std::size_t surface = 0;  //!< S_s: samples drawn inside triangles (§6)
  std::size_t feature = 0;  //!< S_f': non-corner samples on the backbones (§7)
  std::size_t corners = 0;  //!< C: one sample per skeleton corner
};

//! §5 formula for one component, uniform or weighted: hexagonal surface sampling with the same
//! spacing as along the features. surface_mass D_s, surface_area A_s, feature_mass D_f and
//! feature_length L_f (D_f = L_f = 0: no features, everything goes to the surface).
//! With sqrt_feature_density the caller passes D_f' = ∫√d dl as feature_mass (ALGORITHM §5 [R]).
//! Always surface + feature + corners == samples.
//! \throw InvalidOptions if samples < corners.
SurfaceFeatureSplit split_surface_features(std::size_t samples, double surface_mass, double surface_area,
                                           double feature_mass, double feature_length, std::size_t corners,
                                           bool sqrt_feature_density = false);

//! Topology of one connected component (faces connected through shared vertices).
struct ComponentTopology {
  std::size_t vertices = 0;  //!< referenced vertices
  std::size_t edges = 0;
  std::size_t faces = 0;
  std::size_t boundary_loops = 0;
  std::size_t genus = 0;  //!< (2 - χ - b) / 2, clamped at 0
  [[nodiscard]] long long euler_characteristic() const {
    return static_cast<long long>(vertices) - static_cast<long long>(edges) + static_cast<long long>(faces);
  }
};

//! The fewest vertices any simplicial triangulation of this surface can have. Closed genus g:
//! Heawood's ⌈(7+√(1+48g))/2⌉ (4 for a sphere, 7 for a torus), except 10 for g = 2
//! [Jungerman & Ringel]. With b > 0 boundary loops the maximum of the lower bounds
//! 3 (a disk), 3b (every loop is a cycle of >= 3 vertices), N(g) - b (coning each loop gives a
//! closed genus-g triangulation) and the Euler/edge-count bound V² - 5V + 6χ >= 0; e.g. 6 for an
//! annulus and for a once-punctured torus. A lower bound: meeting it does not promise that every
//! original vertex can be deleted, but a smaller budget makes that impossible.
std::size_t minimum_vertices(const ComponentTopology& topology);

//! Options reserved for the feature pass (§2, §7). Defaults: no features, all samples are
//! surface samples (uniform and adaptive density alike; the density comes from R.density).
struct PartitionOptions {
  //! Split each component's budget between the surface and R's feature edges (R.feature: creases
  //! and boundary). Off: feature edges get no dedicated samples.
  bool use_features = false;
  //! The skeleton's corner vertices (§2.2); each is one sample of its component. Only with
  //! use_features.
  std::vector<Index> corners;
  //! Integrate √d rather than d along the features (ALGORITHM §5 [R]).
  bool sqrt_feature_density = false;
};

//! The budget of every connected component and its surface/feature split. Components are
//! numbered in the order of their first face in R's face order.
struct ComponentBudget {
  std::vector<Index> component_of_face;      //!< per face of R
  std::vector<std::size_t> samples;          //!< per component: S_c, Σ == S
  std::vector<std::size_t> surface_samples;  //!< per component: S_s (the triangle sampling budget)
  std::vector<std::size_t> feature_samples;  //!< per component: non-corner skeleton samples S_f'
  std::vector<std::size_t> corner_samples;   //!< per component: C
  std::vector<std::size_t> minimum;          //!< per component: minimum_vertices(topology)
  std::vector<ComponentTopology> topology;   //!< per component
  std::vector<double> surface_mass;          //!< per component: D_s = Σ area·(d0+d1+d2)/3
  std::vector<double> feature_mass;          //!< per component: D_f (0 without features)

  [[nodiscard]] std::size_t num_components() const { return samples.size(); }
};

//! Splits the vertex budget S among the components of R and inside each component between the
//! surface and the features (see the file comment). The ideal share of a component is its
//! expected count under one global spacing: (S_s/D_s)·D_s,c (+ r·D_f,c + C_c with features).
//! Shares are rounded by largest remainder (ties: lower component index), then every component
//! below its minimum_vertices is lifted to it, one sample at a time from the component holding
//! the most samples (ties: lower index) that stays at or above its own minimum. Deterministic.
//! \throw InvalidOptions if S is below Σ minimum_vertices (the message names the component).
//! \throw InvalidInput if a component has zero area.
ComponentBudget partition_budget(const ReferenceMesh& R, std::size_t total_samples,
                                 const PartitionOptions& options = {});

}  // namespace isoremesh
