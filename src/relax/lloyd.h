// Relaxation of the evolving mesh (paper §5; ALGORITHM.md §9, §13): Lloyd iterations towards a
// weighted centroidal Voronoi tessellation with every vertex kept exactly on the reference mesh,
// Delaunay flips between iterations, and Gauss–Seidel (colour classes) or Jacobi updates, both
// independent of the thread count.
#pragma once

#include <cstddef>
#include <functional>

#include "mesh/evolving_mesh.h"
#include "mesh/reference_mesh.h"
#include "relax/feature_lloyd.h"
#include "relax/relocator.h"

namespace isoremesh {

//! In which order the vertices move within one Lloyd iteration (ALGORITHM.md §13).
enum class RelaxOrdering {
  //! All vertices move with respect to the previous iteration's cells (double buffering): the
  //! textbook Lloyd step. Moves that fold a triangle together with a neighbour's move are undone
  //! in a serial pass.
  jacobi,
  //! Gauss–Seidel over a greedy vertex colouring: the colour classes move one after the other,
  //! in place, each class in parallel (no two of its vertices share a triangle). Converges faster
  //! per iteration, needs no undo pass, and depends on the colouring, never on the thread count.
  colored,
};

struct RelaxOptions {
  int iterations = 100;  //!< Lloyd iterations (the paper's K = 100)
  int threads = 0;       //!< worker threads; 0 = all cores. Results do not depend on it.
  //! The CVT weight is ρ = d^exponent. 2 keeps the areal sample density ∝ d (ALGORITHM.md §9);
  //! the authors' code used 3 at the cell vertices.
  double density_exponent = 2.0;
  bool flip_between_iterations = true;  //!< restore Delaunay before each iteration and after the last
  RelocationMethod relocation = RelocationMethod::trace;
  std::size_t patch_cache_mb = 256;  //!< patch relocation: cache cleanup threshold in MiB (paper: 256)
  RelaxOrdering ordering = RelaxOrdering::colored;
  //! ω: each vertex moves by ω·(v* − v) in its flattened ring (over-relaxation for ω > 1; the
  //! fold guard still applies). Must lie in (0, 2). Lloyd converges slowly, so within the fixed
  //! 100 iterations a longer step reaches a lower CVT energy. Measured (colored ordering, 100
  //! iterations; average of per-triangle minimum angles in degrees, ω = 1.0 / 1.8):
  //! igea→10k 53.43 / 54.27, horse→6k 53.46 / 54.20, mannequin→5k 53.48 / 54.38,
  //! bumpy torus→5k 53.74 / 54.40, fandisk→4k with features 52.74 / 53.25. (Jacobi, ω = 1:
  //! 53.28, 53.21, 53.32, 53.41, 52.53.) ω = 1.9 is similar, 1.3–1.7 in between.
  double over_relaxation = 1.8;
  //! The last this many of the `iterations` move each vertex to the optimal Delaunay
  //! triangulation (ODT) position of its flattened fan instead of its Lloyd centroid: the
  //! circumcentres of the fan triangles averaged with weights area × density (Chen & Xu 2004,
  //! Alliez et al. 2005; relaxation::odt_centre), at step 1. The CVT spaces the vertices; the ODT
  //! steps then widen the triangles' angles, which the CVT energy does not reward directly.
  //! Measured (remesh, seed 1, 100 iterations in all; Avg∠ without / with 5 ODT steps):
  //! horse→6k 53.96 / 54.20, igea→10k 54.27 / 54.51, mannequin→5k 53.95 / 54.18, fandisk→4k
  //! with features 53.30 / 53.53 (README, "ODT steps").
  int odt_iterations = 0;
  //! An ODT move is refused if it leaves the fan's smallest angle below both this (degrees) and
  //! its value before the move (ODT moves near thin parts otherwise cost Min∠: horse seed 2,
  //! 30.1° → 19.5° without the guard). 0 turns the guard off.
  double odt_guard_deg = 35.0;
  //! A vertex without a valid Voronoi cell (self-intersecting or degenerate, where the ring is
  //! far from Delaunay) moves towards the centroid of its flattened 1-ring polygon instead of
  //! staying where it is.
  bool ring_centroid_fallback = false;
  //! A move is refused if it would leave a triangle of the fan with a smallest angle below this
  //! (degrees) that was wider before; 0 turns the guard off. Where R bends sharply at the scale
  //! of the ring (thin parts such as the horse's ears) the cells are unreliable, and without the
  //! guard Lloyd steps can push a vertex onto a neighbour.
  double sliver_guard_deg = 10.0;
  //! After the last iteration, vertices of triangles whose smallest angle is below this
  //! (degrees) are moved, one at a time, to whichever of a few nearby targets (Lloyd centroid,
  //! ring centroid, halfway to either) widens the smallest angle of their fan most; up to 4 such
  //! passes, each followed by Delaunay flips. 0 turns it off.
  double polish_below_deg = 30.0;
  //! How feature (crease and boundary) vertices move: frozen as in the paper, or along their
  //! input backbone polyline after each iteration (relax/feature_lloyd.h).
  relaxation::FeatureRelaxation feature_relaxation = relaxation::FeatureRelaxation::frozen;
  //! Turn (degrees) above which interior backbone vertices are barriers for feature moves
  //! (FeatureRelaxer); 0: none.
  double feature_kink_barrier_deg = 0.0;
  //! Error pins (relax/error_pins.h): before iterations 10, 30, 50 and 70% of the way (runs of
  //! at least 10 iterations), every input vertex farther from the mesh than this many edge
  //! lengths (of the nearest triangle) gets a nearby free vertex moved onto it, which then stays
  //! within a quarter edge length of it (also in the polish); 0 turns it off. Uniform relaxation
  //! otherwise cuts off the tips of blades thinner than the edge length (the horse's ears).
  double pin_far_ratio = 0.0;
  double pin_tether = 0.25;         //!< a pinned vertex may move this many edge lengths from its pin
  double pin_min_angle_deg = 15.0;  //!< a pinned vertex's fan must keep angles of at least this
  //! Error snap (relax/error_pins.h, snap_far_points): after the last iteration, before the
  //! polish, one pass (followed by Delaunay flips) in which every input vertex farther
  //! from the mesh than this many edge lengths gets a nearby vertex moved exactly onto it. The
  //! move must not fold a triangle, nor make an angle below snap_move_angle_deg, nor take other
  //! input vertices farther away than snap_gain times the snapped one's distance. Then the
  //! neighbours whose fans have an angle below snap_polish_deg are polished (if that leaves no
  //! input vertex farther than the limit), and the whole is undone unless every triangle at the
  //! vertex and the polished neighbours keeps snap_min_angle_deg. Snapped vertices stay put
  //! (also in the polish). 0 turns it off.
  double snap_far_ratio = 0.0;
  double snap_move_angle_deg = 20.0;
  double snap_polish_deg = 40.0;
  double snap_min_angle_deg = 35.0;
  double snap_gain = 0.9;
  //! At most this share of the vertices is snapped (the farthest input vertices first): each
  //! snap costs some triangle quality, and only the largest errors set the Hausdorff distance.
  //! Measured over seeds 1–5 (README): 1% costs bones→3000 0.4° of Avg∠ for no gain in
  //! Hausdorff, 0.3% leaves the horse's ear tip (seed 1) at 7.4e-3 instead of 6.4e-3.
  double snap_max_share = 0.005;
  //! Gap repair (relax/gap_repair.h, repair_gaps): after the polish, one pass in which every
  //! triangle whose centroid or an edge midpoint lies farther from R than this many of its edge
  //! lengths gets one edge flipped or one vertex moved towards R, whichever brings it closest,
  //! if the changed triangles keep angles of at least gap_min_angle_deg, none folds, their
  //! largest distance drops below gap_gain times its value, and no vertex of R is taken farther
  //! than gap_gain times the repaired distance. At most gap_max_share of the vertex count, the
  //! farthest first. Snapped vertices do not move. 0 turns it off.
  double gap_far_ratio = 0.0;
  double gap_min_angle_deg = 35.0;
  double gap_gain = 0.9;
  //! A flip whose triangles fall below gap_min_angle_deg by less than this (degrees) is tried with
  //! one vertex of its quad moved towards its ring's centroid to lift them above it; 0: off.
  double gap_nudge_deg = 10.0;
  double gap_max_share = 0.005;
  //! Called after each iteration with (iterations done, total); return false to stop early.
  std::function<bool(int iteration, int total)> progress;
};

//! Counters are summed over all iterations; mean_step_over_edge is for the last iteration.
struct RelaxStats {
  int iterations_done = 0;
  // Wall time of each phase, summed over the iterations.
  double seconds_setup = 0;     //!< relocator, colouring, caches and feature relaxer set-up
  double seconds_lloyd = 0;     //!< the Lloyd moves of the surface vertices
  double seconds_features = 0;  //!< the moves of the feature vertices along their lines
  double seconds_flips = 0;     //!< Delaunay flips between the iterations
  double seconds_pins = 0;      //!< error pins (finding far input vertices, pinning, their flips)
  double seconds_snap = 0;      //!< the error snap after the last iteration, with its flips
  double seconds_polish = 0;    //!< repair moves after the last iteration
  double seconds_gaps = 0;      //!< gap repair after the polish
  std::size_t flips = 0;
  std::size_t moves = 0;    //!< vertex updates that changed the surface point
  std::size_t skipped = 0;  //!< free vertices left in place: invalid cell, failed or blocked relocation, fold
  std::size_t blocked_by_barrier = 0;  //!< moves cut short (or prevented) by a feature/boundary of R
  std::size_t rejected_folds = 0;   //!< moves undone because they would invert a triangle (part of skipped)
  double mean_step_over_edge = 0;   //!< mean |v*| / mean spoke length over the moved vertices
  std::size_t polished = 0;         //!< repair moves after the last iteration (polish_below_deg)
  std::size_t feature_movable = 0;  //!< feature vertices that may move along their backbone
  std::size_t feature_moves = 0;    //!< their moves, summed over the iterations
  std::size_t pinned = 0;           //!< vertices moved onto far input vertices and fixed (pin_far_ratio)
  std::size_t pin_passes = 0;       //!< passes run; a pass that finds no far input vertex is the last
  std::size_t snapped = 0;          //!< vertices moved onto far input vertices at the end (snap_far_ratio)
  std::size_t gap_flips = 0;        //!< gap repair: edges flipped to bring the result closer to R
  std::size_t gap_moves = 0;        //!< gap repair: vertices moved towards R
  relaxation::RelocatorStats relocation;  //!< patch cache counters at the end (zero for tracing)
};

//! Runs options.iterations Lloyd iterations on mesh. Vertices flagged kVertexFeature or
//! kVertexCorner, boundary vertices, vertices with an incident feature edge, and isolated or
//! deleted vertices stay bitwise fixed. Every vertex's surface point stays on R and positions are
//! recomputed from the surface points (invariant I0). A move is undone if it would turn a
//! triangle that agreed with R's normals into one that is inverted or degenerate.
//! \throw InvalidInput if the mesh's per-vertex arrays do not match its vertices or a surface
//! point lies outside R; InvalidOptions for negative iterations/threads or a non-finite exponent.
RelaxStats relax(EvolvingMesh& mesh, const ReferenceMesh& reference, const RelaxOptions& options);

}  // namespace isoremesh
