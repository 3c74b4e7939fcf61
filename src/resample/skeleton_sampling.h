// Analytic skeleton sampling (paper §4.3; ALGORITHM.md §7): every backbone receives a whole
// number of samples, the rounding error carried to the next backbone, placed so that each gap
// between consecutive samples holds the same mass (a 1D weighted CVT stand-in). Corners are
// kept exactly as they are.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/reference_mesh.h"
#include "resample/mutual_tessellation.h"
#include "resample/partition.h"

namespace isoremesh {

struct SkeletonSamplingOptions {
  //! Integrate sqrt(d) instead of d along the features (ALGORITHM.md §5 [R]); must match the
  //! partition's choice.
  bool sqrt_density = false;
  //! A sample this close (as a fraction of its edge) to an edge end is snapped onto that
  //! original vertex, which is then kept ([A] uses 1e-5).
  double snap = 1e-5;
  //! Chord tolerance [R, beyond the paper]: where a backbone bends so much that the spacing of
  //! the partition would cut its curve by more than this distance (the sagitta h^2 kappa / 8), the
  //! 1D density is raised locally so that it does not. Absolute length; <= 0: off.
  double chord_tolerance = 0.0;
  //! Vertices where a backbone turns by more than this (degrees) are kinks, not curvature: no
  //! spacing rounds them, so chord refinement leaves them out (else it crowds samples there).
  double chord_max_turn_deg = 60.0;
  //! Chord refinement makes the 1D density at most this many times the partition's.
  double chord_max_refinement = 4.0;
  //! Per backbone of R.skeleton: refine only those with a nonzero entry; empty: all.
  std::vector<std::uint8_t> chord_backbones;
};

struct SkeletonSampling {
  EdgeSamples edge_samples;          //!< samples strictly inside R's feature edges (canonical side)
  std::vector<Index> kept_vertices;  //!< R vertices that are samples: corners, then snapped samples
  std::vector<std::uint8_t> corner;  //!< per R vertex: 1 for skeleton corners
  //! Per component: feature samples placed (edge samples + snapped vertices, corners excluded).
  std::vector<std::size_t> placed;
};

//! Mass of a backbone edge from u to w of length l: l·(d_u + d_w)/2 (with sqrt(d) if asked).
//! Samples each backbone of R.skeleton with budget.feature_samples of its component:
//! R_f^{-1} = D_f / (B_o + S_f'); open backbones get round(M/R_f^{-1} − 1) samples, closed ones
//! round(M/R_f^{-1}), at least 3 for a closed loop and 2 for an open loop through one corner so
//! that it keeps its shape. May place a few more or fewer than S_f' (see `placed`): the caller
//! gives the difference to the surface.
SkeletonSampling sample_skeleton(const ReferenceMesh& R, const ComponentBudget& budget,
                                 const SkeletonSamplingOptions& options = {});

}  // namespace isoremesh
