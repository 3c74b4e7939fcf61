// The pipeline of the paper (Figure 1): input -> reference mesh (pre-processing, read-only
// afterwards) -> resampled mesh -> relaxed mesh. The stages never call each other; this file
// calls them in order and hands each one's result to the next.
#include "isoremesh/remesh.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/validate.h"
#include "mesh/validated_adjacency.h"
#include "preprocess/density.h"
#include "preprocess/feature_grading.h"
#include "preprocess/preprocess.h"
#include "preprocess/surface_grading.h"
#include "relax/lloyd.h"
#include "resample/nonuniform_sampling.h"
#include "resample/resample.h"

namespace isoremesh {

namespace {

class StageClock {
 public:
  explicit StageClock(std::vector<StageTiming>& timings) : timings_(timings) {}
  void done(std::string stage) {
    const auto now = std::chrono::steady_clock::now();
    timings_.push_back({std::move(stage), std::chrono::duration<double>(now - start_).count()});
    start_ = now;
  }

 private:
  std::vector<StageTiming>& timings_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void report_progress(const RemeshOptions& options, std::string_view stage, double fraction) {
  if (options.progress && !options.progress(stage, fraction)) throw RemeshFailure("cancelled");
}

}  // namespace

RemeshResult remesh(const TriangleMesh& input, const RemeshOptions& options) {
  if (options.target_vertices == 0) throw InvalidOptions("the target vertex count must be positive");
  if (options.iterations < 0) throw InvalidOptions("the number of Lloyd iterations must not be negative");
  if (!(options.feature_tolerance >= 0.0) && options.feature_tolerance != kFeatureToleranceAuto)
    throw InvalidOptions("the feature tolerance must be non-negative");
  const bool auto_tolerance =
      options.feature_tolerance == kFeatureToleranceAuto && options.feature_angle_deg >= 0.0;
  if (!(options.kink_refinement == 0.0 || options.kink_refinement >= 1.0 ||
        options.kink_refinement == kKinkRefinementAuto))
    throw InvalidOptions("the kink refinement must be 0 (off) or at least 1");
  const double feature_tolerance = options.feature_tolerance != kFeatureToleranceAuto
                                       ? options.feature_tolerance
                                   : options.feature_angle_deg >= 0.0 ? kDefaultFeatureTolerance
                                                                      : 0.0;
  // Kink refinement rides on the feature tolerance (the chord bound it refines to).
  const double kink_factor = options.kink_refinement != kKinkRefinementAuto ? options.kink_refinement
                             : auto_tolerance                               ? kDefaultKinkRefinement
                                                                            : 0.0;
  const bool kink_refinement = kink_factor > 1.0 && feature_tolerance > 0.0;
  if (!(options.surface_tolerance >= 0.0) && options.surface_tolerance != kSurfaceToleranceAuto)
    throw InvalidOptions("the surface tolerance must be non-negative");
  const double surface_tolerance = options.surface_tolerance != kSurfaceToleranceAuto
                                       ? options.surface_tolerance
                                   : options.feature_angle_deg >= 0.0 ? kDefaultSurfaceTolerance
                                                                      : 0.0;
  if (!(options.density_exponent >= 0.0)) throw InvalidOptions("the density exponent must be non-negative");
  if (options.slice && !(options.slice_spacing > 0.0 && std::isfinite(options.slice_spacing)))
    throw InvalidOptions("the slicing grid spacing must be positive");
  if (!(options.pin_far_ratio >= 0.0) || !std::isfinite(options.pin_far_ratio))
    throw InvalidOptions("the error pin ratio must be finite and non-negative");
  if (!(options.snap_far_ratio >= 0.0) || !std::isfinite(options.snap_far_ratio))
    throw InvalidOptions("the error snap ratio must be finite and non-negative");
  if (options.odt_iterations < 0) throw InvalidOptions("the number of ODT iterations must be non-negative");
  if (!(options.odt_guard_deg >= 0.0 && options.odt_guard_deg < 60.0))
    throw InvalidOptions("the ODT guard angle must lie in [0, 60) degrees");
  if (!(options.snap_min_angle_deg >= 0.0 && options.snap_min_angle_deg < 60.0))
    throw InvalidOptions("the error snap angle must lie in [0, 60) degrees");
  if (!(options.gap_far_ratio >= 0.0) || !std::isfinite(options.gap_far_ratio))
    throw InvalidOptions("the gap repair ratio must be finite and non-negative");
  if (!(options.gap_min_angle_deg >= 0.0 && options.gap_min_angle_deg < 60.0))
    throw InvalidOptions("the gap repair angle must lie in [0, 60) degrees");
  RemeshResult result;
  StageClock clock(result.timings);

  TriangleMesh mesh = input;
  // User densities ride along as a vertex property, so that validation's dropping of unreferenced
  // vertices keeps them matched to their vertices.
  const bool user_density = options.density.mode == DensityMode::user;
  const std::string density_key = "\x01isoremesh-density";
  check_density_options(options.density);
  if (user_density) {
    check_user_density(options.density.values, input.num_vertices(), options.density.values_name,
                       options.input_name);
    mesh.vertex_properties[density_key] = options.density.values;
  }
  std::vector<Index> across;  // the face-edge adjacency validation builds, for the reference mesh
  const ValidationReport validation = validate_mesh(mesh, options.input_name, {}, across);
  result.warnings = validation.warnings;
  clock.done("validate");

  report_progress(options, "pre-process", 0.0);
  PreprocessOptions preprocess_options;
  preprocess_options.threads = options.threads;
  preprocess_options.features.angle_deg = options.feature_angle_deg;
  preprocess_options.features.user_edges = options.feature_edges;
  preprocess_options.features.corner_angle_deg = options.corner_angle_deg;
  // With a feature tolerance, kinks that no spacing can round within it become corners (samples).
  if (feature_tolerance > 0.0 && options.corner_angle_deg < 0.0) {
    preprocess_options.features.corner_angle_deg = kToleranceKinkAngleDeg;
    // The default tolerance only where both wedges can be meshed; a given one at every kink, as
    // before (on fandisk's 19.4° V tip the corner costs Min∠, the line vertex costs more: README).
    if (auto_tolerance) preprocess_options.features.corner_min_sector_deg = kToleranceKinkMinSectorDeg;
  }
  preprocess_options.features.min_backbone_length = options.min_feature_length;
  preprocess_options.density = options.density;
  if (user_density) {
    preprocess_options.density.values = std::move(mesh.vertex_properties[density_key]);
    mesh.vertex_properties.erase(density_key);
  }
  if (options.slice) {
    double area = 0.0;
    for (const Triangle& t : mesh.faces) {
      const Vec3& a = mesh.positions[t[0]];
      area += 0.5 * norm(cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a));
    }
    preprocess_options.slice.spacing =
        slice_spacing_for_budget(area, options.target_vertices, options.slice_spacing);
  }
  SliceStats slice_stats;
  ReferenceMesh reference =
      preprocess(mesh, preprocess_options, options.input_name, &slice_stats, std::move(across));
  std::vector<std::uint8_t> chord_backbones;
  if (feature_tolerance > 0.0) {
    FeatureGradingOptions grading;
    grading.target_vertices = options.target_vertices;
    grading.tolerance = feature_tolerance * reference.bbox_diagonal;
    grading.max_turn_deg = kToleranceKinkAngleDeg;
    if (auto_tolerance) {
      grading.trigger = kAutoFeatureTrigger * reference.bbox_diagonal;
      grading.gradation = kAutoFeatureGradation;
    } else {
      // A given tolerance keeps its earlier behaviour: one round at the ungraded mass (the fixed
      // point costs fandisk's Min∠ with --corner-angle 60: 20.3 -> 10.2°; README).
      grading.max_rounds = 1;
    }
    if (kink_refinement) {
      grading.kink_max_refinement = kink_factor;
      grading.kink_gradation = kKinkGradation;
    }
    FeatureGradingStats graded = grade_density_at_features(reference, grading);
    if (kink_refinement) mark_kink_wedges(reference, kToleranceKinkAngleDeg);
    if (grading.trigger > 0.0) chord_backbones = std::move(graded.refined_backbones);
  }
  if (surface_tolerance > 0.0) {
    SurfaceGradingOptions grading;
    grading.target_vertices = options.target_vertices;
    grading.tolerance = surface_tolerance * reference.bbox_diagonal;
    grading.gradation = kDefaultSurfaceGradation;
    grade_density_at_surface(reference, grading);
  }
  if (options.slice) {
    // The density statistics stay over the input's vertices, not the interpolated cut points.
    std::vector<double> input_density;
    input_density.reserve(reference.num_vertices());
    for (Index v = 0; v < reference.num_vertices(); ++v)
      if (reference.input_vertex[v] != kInvalidIndex) input_density.push_back(reference.density[v]);
    result.density = density_stats(input_density, options.density.mode);
  } else {
    result.density = density_stats(reference.density, options.density.mode);
  }
  clock.done("pre-process");
  if (options.slice) {
    // Slicing runs inside pre-processing; report it as a stage of its own.
    result.timings.back().seconds = std::max(0.0, result.timings.back().seconds - slice_stats.seconds);
    result.timings.push_back({"slice", slice_stats.seconds});
    result.slice = {true,
                    slice_stats.spacing,
                    slice_stats.faces_before,
                    slice_stats.faces_after,
                    slice_stats.vertices_before,
                    slice_stats.vertices_after,
                    slice_stats.edges_cut};
  }

  report_progress(options, "resample", 0.0);
  ResampleOptions resample_options;
  resample_options.target_vertices = options.target_vertices;
  resample_options.seed = options.seed;
  resample_options.feature_chord_tolerance = feature_tolerance;
  resample_options.feature_chord_backbones = std::move(chord_backbones);
  resample_options.sampler = density_sampler(reference, NonuniformMethod::inversion);
  EvolvingMesh evolving = resample(reference, resample_options, &result.resample);
  result.resample.backbones = reference.skeleton.backbones.size();
  result.resample.open_backbones = reference.skeleton.open_backbones;
  result.resample.corners = reference.skeleton.corners.size();
  evolving.permute_vertices(locality_vertex_order(evolving.mesh.triangles(), evolving.mesh.vertices_size()));
  clock.done("resample");

  RelaxOptions relax_options;
  relax_options.iterations = options.iterations;
  relax_options.threads = options.threads;
  relax_options.density_exponent = options.density_exponent;
  relax_options.relocation = options.relocation;
  relax_options.patch_cache_mb = options.patch_cache_mb;
  if (kink_refinement) relax_options.feature_kink_barrier_deg = kToleranceKinkAngleDeg;
  switch (options.feature_relaxation) {
    case FeatureRelaxation::frozen:
      relax_options.feature_relaxation = relaxation::FeatureRelaxation::frozen;
      break;
    case FeatureRelaxation::line:
      relax_options.feature_relaxation = relaxation::FeatureRelaxation::line;
      break;
    case FeatureRelaxation::surface:
      relax_options.feature_relaxation = relaxation::FeatureRelaxation::surface;
      break;
  }
  relax_options.odt_iterations = std::min(options.odt_iterations, options.iterations);
  relax_options.odt_guard_deg = options.odt_guard_deg;
  relax_options.pin_far_ratio = options.pin_far_ratio;
  relax_options.snap_far_ratio = options.snap_far_ratio;
  relax_options.snap_min_angle_deg = options.snap_min_angle_deg;
  relax_options.gap_far_ratio = options.gap_far_ratio;
  relax_options.gap_min_angle_deg = options.gap_min_angle_deg;
  if (options.progress) {
    relax_options.progress = [&](int iteration, int total) {
      return options.progress("relax", total > 0 ? static_cast<double>(iteration) / total : 1.0);
    };
  }
  const RelaxStats relax_stats = relax(evolving, reference, relax_options);
  if (relax_stats.iterations_done < options.iterations) throw RemeshFailure("cancelled");
  result.relax.iterations = relax_stats.iterations_done;
  result.relax.flips = relax_stats.flips;
  result.relax.moves = relax_stats.moves;
  result.relax.skipped = relax_stats.skipped;
  result.relax.pinned = relax_stats.pinned;
  result.relax.pin_passes = relax_stats.pin_passes;
  result.relax.snapped = relax_stats.snapped;
  result.relax.gap_flips = relax_stats.gap_flips;
  result.relax.gap_moves = relax_stats.gap_moves;
  result.relax.mean_step = relax_stats.mean_step_over_edge;
  result.relax.feature_movable = relax_stats.feature_movable;
  result.relax.feature_moves = relax_stats.feature_moves;
  result.relax.relocation = options.relocation;
  result.relax.cache_hits = relax_stats.relocation.cache_hits;
  result.relax.cache_misses = relax_stats.relocation.cache_misses;
  result.relax.cache_evictions = relax_stats.relocation.cache_evictions;
  result.relax.cache_peak_bytes = relax_stats.relocation.cache_peak_bytes;
  result.relax.patch_failures = relax_stats.relocation.patch_failures;
  result.relax.phases = {{"setup", relax_stats.seconds_setup},       {"lloyd", relax_stats.seconds_lloyd},
                         {"features", relax_stats.seconds_features}, {"flips", relax_stats.seconds_flips},
                         {"pins", relax_stats.seconds_pins},         {"snap", relax_stats.seconds_snap},
                         {"polish", relax_stats.seconds_polish},     {"gaps", relax_stats.seconds_gaps}};
  clock.done("relax");

  result.mesh = evolving.to_triangle_mesh();
  result.surface_points.resize(evolving.refs.size());
  for (std::size_t v = 0; v < evolving.refs.size(); ++v)
    result.surface_points[v] = reference.to_input(evolving.refs[v]);
  // A sliced R's faces lie inside the input's: the output vertices are re-evaluated on the input
  // faces (a round-off change) so that each is its surface point on the input bit for bit, as
  // without slicing; corners and feature points keep their exact zero and unit coordinates.
  if (options.slice)
    for (std::size_t v = 0; v < result.surface_points.size(); ++v)
      result.mesh.positions[v] = evaluate(mesh, result.surface_points[v]);
  for (Index h = 0; h < evolving.mesh.halfedges_size(); h += 2) {
    if (evolving.mesh.is_deleted_halfedge(h) || !evolving.mesh.is_feature_edge(h)) continue;
    const Index a = evolving.mesh.from_vertex(h), b = evolving.mesh.to_vertex(h);
    result.feature_edges.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(result.feature_edges.begin(), result.feature_edges.end());
  for (Index v = 0; v < evolving.mesh.vertices_size(); ++v)
    if (evolving.mesh.feature_valence(v) > 0) ++result.feature_vertices;
  if (result.mesh.num_vertices() != options.target_vertices)
    throw RemeshFailure(fmt::format("the result has {} vertices instead of {}", result.mesh.num_vertices(),
                                    options.target_vertices));
  return result;
}

}  // namespace isoremesh
