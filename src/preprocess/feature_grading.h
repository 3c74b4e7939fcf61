// Feature grading [R, beyond the paper]: where a feature line bends so much that the sample
// spacing of the budget would cut it by more than a tolerance (a tight arc, a small hole), the
// density is raised so that the spacing there follows the line, and the raise fades into the
// surface with a bounded gradation, so that the surface samples next to the line match the
// finer feature samples (the triangles there stay well shaped).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/reference_mesh.h"

namespace isoremesh {

struct FeatureGradingOptions {
  std::size_t target_vertices = 0;  //!< N of the remesh (sets the spacing of the density)
  double tolerance = 0.0;           //!< largest allowed chord distance (absolute length); <= 0: off
  //! Growth of the allowed spacing per unit of distance from the line (a Lipschitz bound on the
  //! sizing field): 0.3 lets the spacing grow by 30% of the distance walked.
  double gradation = 0.3;
  //! The spacing is refined by at most this factor (the density by its square).
  double max_refinement = 4.0;
  //! Vertices whose line turns by more than this (degrees) are kinks, not curvature: they are
  //! left out (refining cannot round a kink; make it a corner to keep it).
  double max_turn_deg = 60.0;
  //! Kinks that stay line vertices (not corners: a wedge too narrow to mesh at a vertex, such as
  //! fandisk's 19.4° V tip) are cut by a chord, as no sample sits on them: when that chord is
  //! farther than `tolerance` from the kink, the spacing there is refined (by at most
  //! kink_max_refinement) so that the nearest samples close in on it, graded out at
  //! kink_gradation. 0: kinks are left out, as with corners.
  double kink_max_refinement = 0.0;
  double kink_gradation = 0.3;
  //! Only backbones that the budget spacing would cut by more than this somewhere (absolute
  //! length; the largest chord error over their vertices) are refined, then all along to
  //! `tolerance`; <= tolerance: every backbone that needs it.
  double trigger = 0.0;
  //! Rounds of the fixed point on the density's mass (each round: sources at the spacing of the
  //! last round's density, then the graded field); 1: the spacing of the ungraded density only.
  int max_rounds = 8;
};

struct FeatureGradingStats {
  std::size_t sources = 0;          //!< feature vertices whose spacing had to be refined
  std::size_t kink_sources = 0;     //!< ... of them kinks (kink_max_refinement)
  std::size_t graded_vertices = 0;  //!< R vertices whose density was raised
  double max_factor = 1.0;          //!< the largest density factor applied
  //! Per backbone of R.skeleton: 1 if it was refined (its line sampling should follow suit).
  std::vector<std::uint8_t> refined_backbones;
  int rounds = 0;  //!< rounds run (0: nothing to refine)
};

//! Spacing of `n` samples with density d(v) over R: sqrt(2 M / (√3 n d(v))), M = ∫ d dA.
//! Raises R.density in place (multiplies it by a factor >= 1); R.skeleton must be built.
FeatureGradingStats grade_density_at_features(ReferenceMesh& r, const FeatureGradingOptions& options);

//! Kink wedges [R, beyond the paper]: marks R.sample_free for the faces at a kink (an interior
//! backbone vertex turning by more than `max_turn_deg`, a narrow V left as a line vertex) whose
//! two edges at the kink are both feature edges: the sector between the two lines is one face
//! there, too narrow for a surface sample (it would be trapped between the lines, in slivers);
//! the line samples alone mesh it. Returns the faces marked; R.sample_free stays empty if none.
std::size_t mark_kink_wedges(ReferenceMesh& r, double max_turn_deg);

}  // namespace isoremesh
