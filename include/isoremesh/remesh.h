//! \file remesh.h
//! Isotropic remeshing by direct resampling (Fuhrmann, Ackermann, Kalbe, Goesele, VMV 2010):
//! pre-processing, resampling with an exact vertex budget and mutual tessellation, then Lloyd
//! relaxation toward a centroidal Voronoi tessellation with every vertex on the input surface.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "isoremesh/density.h"
#include "isoremesh/mesh.h"

namespace isoremesh {

//! Called with the stage name and the fraction done in [0, 1]; return false to cancel (the
//! call then throws RemeshFailure("cancelled")).
using ProgressCallback = std::function<bool(std::string_view stage, double fraction)>;

//! How relaxation moves a vertex back onto the input surface (ALGORITHM.md §10).
enum class RelocationMethod {
  trace,  //!< straightest-path tracing over the input: deterministic, no memory
  patch,  //!< the paper's parametrised patches (mean value coordinates) with a patch cache
};

//! How feature (crease and boundary) vertices move during relaxation.
enum class FeatureRelaxation {
  frozen,   //!< they stay where resampling put them (the paper)
  line,     //!< 1D Lloyd along the input feature polyline: centroid of the 1D Voronoi cell
  surface,  //!< along the polyline by the tangential part of their surface Voronoi cell's centroid
};

//! With RemeshOptions::feature_tolerance, feature lines turning by more than this (degrees) at a
//! vertex get a corner there unless corner_angle_deg is given.
inline constexpr double kToleranceKinkAngleDeg = 60.0;
//! With the automatic tolerance, only where the surface angle at the vertex on each side of the
//! line is at least this (degrees): a corner inside a narrower wedge leaves a triangle with an
//! angle below it.
inline constexpr double kToleranceKinkMinSectorDeg = 30.0;
//! RemeshOptions::feature_tolerance's default: kDefaultFeatureTolerance when crease detection is
//! on (feature_angle_deg >= 0), off otherwise.
inline constexpr double kFeatureToleranceAuto = -1.0;
//! The automatic feature tolerance, a fraction of the bounding-box diagonal.
inline constexpr double kDefaultFeatureTolerance = 0.0008;
//! ... applied only to the feature lines that the uniform spacing would cut by more than this
//! fraction of the diagonal somewhere (small holes, tight arcs), all along those lines.
inline constexpr double kAutoFeatureTrigger = 0.001;
//! ... with the density raise around them graded out this gently (the allowed spacing grows by
//! 0.15 per unit of distance, FeatureGradingOptions::gradation; a given tolerance uses 0.3), so
//! that the surface next to a refined line (a small hole's wall, a chamfer) follows it.
inline constexpr double kAutoFeatureGradation = 0.15;
//! The gradation of the density raise around a refined kink (RemeshOptions::kink_refinement).
inline constexpr double kKinkGradation = 0.3;
//! RemeshOptions::kink_refinement's default: kDefaultKinkRefinement with the automatic feature
//! tolerance, off otherwise.
inline constexpr double kKinkRefinementAuto = -1.0;
//! The automatic kink refinement: the spacing at a kink may shrink to 1/16 of the budget's.
inline constexpr double kDefaultKinkRefinement = 16.0;

//! RemeshOptions::surface_tolerance's default: kDefaultSurfaceTolerance when crease detection is
//! on (feature_angle_deg >= 0, CAD mode), off otherwise.
inline constexpr double kSurfaceToleranceAuto = -1.0;
//! The automatic surface tolerance, a fraction of the bounding-box diagonal.
inline constexpr double kDefaultSurfaceTolerance = 0.0014;
//! ... with the density raise graded out this gently (the allowed spacing grows by this much per
//! unit of distance from the curved parts, SurfaceGradingOptions::gradation).
inline constexpr double kDefaultSurfaceGradation = 0.15;

struct RemeshOptions {
  std::size_t target_vertices = 0;  //!< N, the exact vertex count of the result (required)
  int iterations = 100;             //!< relaxation iterations (paper: 100 Lloyd iterations)
  //! The last this many of the iterations take the optimal Delaunay triangulation (ODT) step
  //! instead of the Lloyd step: each vertex moves to the area- and density-weighted mean of its
  //! fan triangles' circumcentres, which widens the angles after the CVT has spaced the vertices
  //! (README, "ODT steps"). 0: Lloyd throughout, as in the paper.
  int odt_iterations = 2;
  //! An ODT move may not leave the smallest angle of the vertex's fan below both this (degrees)
  //! and its value before the move; 0 turns the guard off. In [0, 60).
  double odt_guard_deg = 35.0;
  std::uint64_t seed = 1;         //!< seed of the sampler; same seed, same output
  int threads = 0;                //!< worker threads for relaxation; 0 = all cores
  double density_exponent = 2.0;  //!< CVT weight rho = d^exponent (ALGORITHM.md §9; [A] used 3)
  //! The density field: uniform (default), from curvature, or user values per input vertex.
  DensityOptions density;
  //! Sharp features: edges whose face normals differ by at least this angle (degrees) are kept
  //! as creases; < 0 turns detection off. Boundary edges are always features.
  double feature_angle_deg = -1.0;
  //! User-tagged feature edges, as pairs of input vertex indices (each must be an edge).
  std::vector<std::array<Index, 2>> feature_edges;
  //! A feature vertex whose line turns by more than this (degrees) becomes a corner; < 0: off.
  double corner_angle_deg = -1.0;
  //! Crease lines shorter than this fraction of the bounding-box diagonal are ignored (scan
  //! noise makes many tiny ones); 0 keeps all.
  double min_feature_length = 0.0;
  //! Kink refinement [R]: with a feature tolerance, kinks of the feature lines that stay line
  //! vertices (turning by more than kToleranceKinkAngleDeg inside a wedge too narrow for a corner,
  //! fandisk's 19.4° V tip) get a spacing refined by up to this factor (>= 1) so that the chord
  //! across the tip meets the tolerance (graded out at kKinkGradation); samples do not move past
  //! such a kink, and the single face of the narrow wedge at it takes no surface sample. 0: off.
  //! kKinkRefinementAuto (the default): kDefaultKinkRefinement with the automatic feature
  //! tolerance, off otherwise. Fandisk -> 4000: the tip's chord 5.7e-3 -> within 1e-3 of the
  //! diagonal, for 0.25° of the average min angle (README, "Kink refinement").
  double kink_refinement = kKinkRefinementAuto;
  //! Feature lines are sampled more densely where they bend (tight arcs, small holes), so that
  //! the output's feature chain stays within this fraction of the bounding-box diagonal of the
  //! input's; the density of the surface next to them is raised to match, fading out with a
  //! bounded gradation. Feature vertices turning by more than kToleranceKinkAngleDeg become
  //! corners unless corner_angle_deg is set (with the automatic tolerance only where both wedges
  //! keep kToleranceKinkMinSectorDeg).
  //! 0: uniform spacing along features, as in the paper. kFeatureToleranceAuto (the default):
  //! with crease detection on, kDefaultFeatureTolerance on the lines uniform spacing would cut by
  //! more than kAutoFeatureTrigger, off otherwise (README, "Feature tolerance").
  double feature_tolerance = kFeatureToleranceAuto;
  //! Surface tolerance: where the surface bends so much that the budget spacing would cut it by
  //! more than this fraction of the bounding-box diagonal (an output edge across a fillet of
  //! curvature κ sags by κh²/8, plus the input's own faceting there), the density is raised so
  //! that the spacing keeps the sag within it, fading out with a bounded gradation; the budget
  //! stays N, so the rest gets a little coarser. A model, not a bound: the longest edges of the
  //! relaxed mesh exceed the spacing (fandisk → 4000 with 0.0014: Hausdorff 1.57–1.73e-3 on
  //! seeds 1–10, 1.8–2.1e-3 off). 0: off. kSurfaceToleranceAuto (the default):
  //! kDefaultSurfaceTolerance with crease detection on, off otherwise (README, "Surface
  //! tolerance").
  double surface_tolerance = kSurfaceToleranceAuto;
  RelocationMethod relocation = RelocationMethod::trace;  //!< see RelocationMethod
  //! Whether and how feature vertices move along their input feature line (they always stay
  //! exactly on it, in order, and corners never move). `surface` is the default because it gives
  //! the better triangles next to creases (README, "Feature vertices in relaxation").
  FeatureRelaxation feature_relaxation = FeatureRelaxation::surface;
  //! Error pins: uniform Lloyd relaxation cuts off the tips of parts thinner than the edge
  //! length (ears, thin blades). At 10, 30, 50 and 70% of the iterations (if there are at least
  //! 10), every input vertex farther from the evolving mesh than this many edge lengths (of the
  //! nearest triangle) gets a nearby vertex moved exactly onto it (only if its fan then keeps
  //! angles of at least 15° and does not fold), which afterwards stays within a quarter edge
  //! length of it while the others relax around it. A pass that finds no far input vertex is the
  //! last. 0 turns it off.
  double pin_far_ratio = 0.5;
  //! Error snap, after the last Lloyd iteration: farthest first, and for at most 0.5% of the
  //! vertices, each input vertex farther from the result than this many edge lengths (of the
  //! nearest triangle) gets a nearby vertex moved exactly onto it, if no triangle folds, no other input
  //! vertex is taken farther away than 0.9 times its distance, and (after the neighbours are polished) every
  //! triangle at the moved vertices keeps angles of at least snap_min_angle_deg; otherwise the move is
  //! undone. Uniform relaxation rounds off sharp rims and tips (the horse's ears, Igea's base) by about half
  //! an edge length. 0 turns it off.
  double snap_far_ratio = 0.25;
  double snap_min_angle_deg = 35.0;  //!< see snap_far_ratio; in [0, 60)
  //! Gap repair, after the polish: the error snap looks at input vertices far from the result, this
  //! step at points of the result (triangle centroids and edge midpoints) far from the input, where an
  //! output edge or triangle spans a notch or concavity of the input narrower than the edge length.
  //! Farthest first, for at most 0.5% of the vertices, each triangle whose farthest such point lies
  //! more than this many of its edge lengths from the input gets one edge flipped to the other
  //! diagonal or one vertex moved towards the input (staying on it), whichever brings it closest (or,
  //! failing both, a flip with one vertex of its quad moved towards its ring's centroid), if
  //! the changed triangles keep angles of at least gap_min_angle_deg, none folds, their largest
  //! distance drops to less than 0.9 times its value, and no input vertex is taken farther away than
  //! 0.9 times the repaired distance. The same flips and moves then serve, within the same budget,
  //! the input points still far from the result: the input vertices the error snap could not
  //! take and the centroids of input faces longer than the output's mean edge. 0 turns it off.
  double gap_far_ratio = 0.25;
  double gap_min_angle_deg = 35.0;  //!< see gap_far_ratio; in [0, 60)
  //! Patch relocation: the cache memory (MiB) above which the 20% least recently used patches
  //! are evicted (paper: 256). With a shared cache the result can depend on the thread count.
  std::size_t patch_cache_mb = 256;
  //! Mesh slicing (ALGORITHM.md §11, [Botsch & Kobbelt 2001]) before parametrisation, for CAD
  //! tessellations with long skinny triangles: the input is cut by the planes of a regular grid
  //! and each face re-triangulated, without changing the surface. Off by default.
  bool slice = false;
  //! The slicing grid spacing as a multiple of the target edge length h = sqrt(2A / (√3·N)) of
  //! N vertices in equilateral triangles over the input's area A.
  double slice_spacing = 1.5;
  std::string input_name = "input";  //!< how error messages name the input (e.g. its file name)
  ProgressCallback progress;         //!< optional
};

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
};

struct ResampleReport {
  std::size_t surface_samples = 0;  //!< samples drawn on the surface
  std::size_t feature_samples = 0;  //!< samples on the feature skeleton, corners included
  std::size_t backbones = 0;        //!< backbones of the input's feature skeleton
  std::size_t open_backbones = 0;
  std::size_t corners = 0;  //!< corners of the skeleton (kept exactly)
  std::size_t old_vertices_removed = 0;
  std::size_t old_vertices_kept = 0;  //!< originals that could not be deleted (they become ordinary vertices)
  std::size_t budget_removals = 0;    //!< random new vertices deleted to meet the budget exactly
  std::size_t flips = 0;              //!< Delaunay flips of the mutual tessellation
};

struct RelaxReport {
  int iterations = 0;
  std::size_t flips = 0;            //!< Delaunay flips between iterations
  std::size_t moves = 0;            //!< vertex moves over all iterations
  std::size_t skipped = 0;          //!< moves refused (no valid cell, or it would fold a triangle)
  std::size_t pinned = 0;           //!< vertices moved onto far input vertices and fixed (pin_far_ratio)
  std::size_t pin_passes = 0;       //!< error pin passes run (a pass that finds no far point is the last)
  std::size_t snapped = 0;          //!< vertices moved onto far input vertices at the end (snap_far_ratio)
  std::size_t gap_flips = 0;        //!< gap repair: edges flipped to bring the result closer to the input
  std::size_t gap_moves = 0;        //!< gap repair: vertices moved towards the input
  double mean_step = 0.0;           //!< mean move of the last iteration, relative to the mean edge length
  std::size_t feature_movable = 0;  //!< feature vertices free to move along their line (not frozen)
  std::size_t feature_moves = 0;    //!< their moves over all iterations
  RelocationMethod relocation = RelocationMethod::trace;
  std::size_t cache_hits = 0;        //!< patch relocation: moves served by a cached patch
  std::size_t cache_misses = 0;      //!< patch relocation: patches built
  std::size_t cache_evictions = 0;   //!< patch relocation: patches evicted by memory cleanups
  std::size_t cache_peak_bytes = 0;  //!< patch relocation: the most memory the cache held
  std::size_t patch_failures = 0;    //!< patch relocation: patches that could not be built (vertex stayed)
  //! Wall time of the relaxation's phases, summed over the iterations, in this order: setup,
  //! lloyd (surface vertex moves), features (moves along feature lines), flips, pins, snap, polish, gaps.
  //! Together they make up the "relax" stage of RemeshResult::timings.
  std::vector<StageTiming> phases;
};

struct SliceReport {
  bool enabled = false;
  double spacing = 0.0;  //!< the absolute grid spacing
  std::size_t faces_before = 0;
  std::size_t faces_after = 0;
  std::size_t vertices_before = 0;
  std::size_t vertices_after = 0;
  std::size_t edges_cut = 0;  //!< input edges that were cut at least once
};

struct RemeshResult {
  TriangleMesh mesh;
  //! For each output vertex, its point on the input mesh (input face index + barycentric), also
  //! with slicing (a sliced face lies inside its input face, so the map back is exact to round-off).
  std::vector<SurfacePoint> surface_points;
  //! The feature edges of the result (creases and boundary), as vertex pairs (a < b), sorted.
  std::vector<std::array<Index, 2>> feature_edges;
  std::size_t feature_vertices = 0;  //!< output vertices on a feature line, corners included
  std::vector<StageTiming> timings;
  std::vector<std::string> warnings;
  ResampleReport resample;
  RelaxReport relax;
  SliceReport slice;
  DensityStats density;  //!< the density field over the input's vertices
};

//! Remeshes `input` to exactly options.target_vertices vertices with the input's topology.
//! \throw InvalidInput if the input is not an orientable 2-manifold triangle mesh (see
//!        validate_mesh), InvalidOptions if the budget is impossible for its topology,
//!        RemeshFailure if a guarantee cannot be met or the progress callback cancelled.
RemeshResult remesh(const TriangleMesh& input, const RemeshOptions& options);

}  // namespace isoremesh
