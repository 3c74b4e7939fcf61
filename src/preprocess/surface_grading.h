// Surface grading [R, beyond the paper]: where the surface bends so much that the sample spacing
// of the budget would leave it by more than a tolerance (the chord of an output edge across a
// fillet sags by about κh²/8), the density is raised so that the spacing there keeps the sag
// within the tolerance, and the raise fades out with a bounded gradation. The analogue for the
// surface of the feature grading (feature_grading.h); only where the error model exceeds the
// tolerance, so that flat and gently curved parts keep the budget spacing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/reference_mesh.h"

namespace isoremesh {

//! The chord error model per vertex of R, over its non-feature edges only (a crease is not
//! curvature). `curvature` estimates the largest principal curvature: with the unsigned mean
//! curvature H = ¼ Σ ℓβ / (A/3) and the angle defect K, H + sqrt(max(H² − K, 0)) (1/r on a
//! cylinder and on a sphere of radius r). At vertices on a feature or the boundary, whose angle
//! defect and 1-ring area are partly the line's, the largest β / w̄ over their curved non-feature
//! edges instead (β the dihedral angle, w̄ the mean height of the two faces over the edge: 1/r
//! across the facets of a fillet of radius r, which end at the lines around it). `facet` is the input's own
//! faceting next to the vertex: the largest w·β/8 over its curved non-feature edges (w the height of an
//! adjacent face over the edge, β the dihedral angle), the sag of a facet of width w bent by β: an output
//! vertex in the middle of a facet is that far inside the input's crease vertices.
struct SurfaceChordModel {
  std::vector<double> curvature;
  std::vector<double> facet;
};
SurfaceChordModel surface_chord_model(const ReferenceMesh& r);

struct SurfaceGradingOptions {
  std::size_t target_vertices = 0;  //!< N of the remesh (sets the spacing of the density)
  double tolerance = 0.0;           //!< largest allowed chord distance (absolute length); <= 0: off
  //! Growth of the allowed spacing per unit of distance from a source (a Lipschitz bound on the
  //! sizing field).
  double gradation = 0.3;
  //! The spacing is refined by at most this factor (the density by its square).
  double max_refinement = 2.0;
  //! The allowed sag of the output's chords is tolerance − facet, but at least this share of
  //! the tolerance (where the input's faceting alone comes near the tolerance).
  double min_sag_share = 0.25;
  //! Rounds of the fixed point on the density's mass (each round: sources at the spacing of the
  //! last round's density, then the graded field); 1: the spacing of the ungraded density only.
  int max_rounds = 8;
};

struct SurfaceGradingStats {
  std::size_t sources = 0;           //!< vertices whose spacing had to be refined
  std::size_t graded_vertices = 0;   //!< vertices whose density was raised
  double max_factor = 1.0;           //!< the largest density factor applied
  double mass = 0.0;                 //!< the mass ∫ d dA at which the final field was graded
  std::vector<std::uint8_t> source;  //!< per vertex: 1 if it is a source (empty when off)
  int rounds = 0;                    //!< rounds run (0: nothing to refine)
};

//! Spacing of `n` samples with density d(v) over R: h(v) = sqrt(2 M / (√3 n d(v))), M = ∫ d dA.
//! A vertex is a source if κ h² / 8 + facet > tolerance; its allowed spacing is
//! sqrt(8 max(tolerance − facet, min_sag_share · tolerance) / κ), at least h / max_refinement.
//! The sizing field min over sources of (allowed spacing + gradation · distance along R's edges)
//! raises R.density in place by (h / size)² where it is below h; repeated with the raised
//! density's mass until the sources and the mass settle.
SurfaceGradingStats grade_density_at_surface(ReferenceMesh& r, const SurfaceGradingOptions& options);

}  // namespace isoremesh
