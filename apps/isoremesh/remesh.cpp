// `isoremesh remesh INPUT OUTPUT -n N`: read, remesh, write, and print a one-screen summary.
#include "isoremesh/remesh.h"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "density_args.h"
#include "huge_pages.h"
#include "isoremesh/errors.h"
#include "isoremesh/feature_edges.h"
#include "isoremesh/io.h"
#include "isoremesh/metrics.h"
#include "report.h"

namespace isoremesh::cli {

namespace {

struct RemeshArgs {
  std::string input;
  std::string output;
  std::size_t vertices = 0;
  int iterations = 100;
  int odt_iterations = RemeshOptions{}.odt_iterations;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string report;
  bool quiet = false;
  bool hausdorff = false;
  bool single_precision = false;
  bool ascii = false;
  bool triangulate = false;
  double features = -1.0;
  double corner_angle = -1.0;
  std::string feature_edges;
  std::string write_features;
  std::string relocation = "trace";
  std::string feature_relaxation = "surface";
  std::size_t patch_cache_mb = RemeshOptions{}.patch_cache_mb;
  double feature_tolerance = RemeshOptions{}.feature_tolerance;
  double surface_tolerance = RemeshOptions{}.surface_tolerance;
  double pin_far = RemeshOptions{}.pin_far_ratio;
  double snap_far = RemeshOptions{}.snap_far_ratio;
  double snap_min_angle = RemeshOptions{}.snap_min_angle_deg;
  double gap_far = RemeshOptions{}.gap_far_ratio;
  double gap_min_angle = RemeshOptions{}.gap_min_angle_deg;
  double min_feature_length = 0.0;
  double kink_refinement = RemeshOptions{}.kink_refinement;
  double density_exponent = 2.0;
  bool slice = false;
  double slice_spacing = RemeshOptions{}.slice_spacing;
  DensityArgs density;
};

// A tolerance option's value: a non-negative number, or 'off' (0).
double parse_tolerance(const std::string& option, const std::string& value) {
  if (value == "off") return 0.0;
  double t = -1.0;
  std::size_t used = 0;
  try {
    t = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !(t >= 0.0) || !std::isfinite(t))
    throw CLI::ValidationError(option, "expects a non-negative number or 'off': " + value);
  return t;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Heap to fault in ahead (prefault_heap): about what a run on a file of this size allocates on
// the main thread's heap (fandisk, 0.4 MB: about 10 MiB; the horse, 2.4 MB: about 45 MiB), and
// nothing for large inputs, whose runs are long and whose peak memory matters more.
std::size_t heap_to_prefault(const std::string& path) {
  constexpr std::uintmax_t kLargeInput = std::uintmax_t{16} << 20;
  constexpr std::size_t kMin = std::size_t{4} << 20, kMax = std::size_t{48} << 20;
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error || size > kLargeInput) return 0;
  return std::clamp(static_cast<std::size_t>(24 * size), kMin, kMax);
}

int run_remesh(const RemeshArgs& args) {
  const bool show_progress = !args.quiet && isatty(fileno(stderr)) != 0;
  prefault_heap(heap_to_prefault(args.input));
  RemeshResult result;
  std::vector<StageTiming> timings;
  auto start = std::chrono::steady_clock::now();
  ReadOptions read_options;
  read_options.triangulate_polygons = args.triangulate;
  const TriangleMesh input = read_mesh(args.input, read_options);
  timings.push_back({"read", seconds_since(start)});
  // The input's topology (for the summary and the same-topology check) is computed on a thread
  // of its own while the library works: pre-processing and resampling run on one core, so the
  // other one is free then. compute_topology does not throw.
  std::future<Topology> input_topology_future =
      std::async(std::launch::async, [&input] { return compute_topology(input); });

  RemeshOptions options;
  options.target_vertices = args.vertices;
  options.iterations = args.iterations;
  options.odt_iterations = args.odt_iterations;
  options.seed = args.seed;
  options.threads = args.threads;
  options.input_name = args.input;
  options.feature_angle_deg = args.features;
  options.corner_angle_deg = args.corner_angle;
  options.relocation = args.relocation == "patch" ? RelocationMethod::patch : RelocationMethod::trace;
  options.patch_cache_mb = args.patch_cache_mb;
  options.feature_relaxation = args.feature_relaxation == "line"      ? FeatureRelaxation::line
                               : args.feature_relaxation == "surface" ? FeatureRelaxation::surface
                                                                      : FeatureRelaxation::frozen;
  options.feature_tolerance = args.feature_tolerance;
  options.surface_tolerance = args.surface_tolerance;
  options.pin_far_ratio = args.pin_far;
  options.snap_far_ratio = args.snap_far;
  options.snap_min_angle_deg = args.snap_min_angle;
  options.gap_far_ratio = args.gap_far;
  options.gap_min_angle_deg = args.gap_min_angle;
  options.min_feature_length = args.min_feature_length;
  options.kink_refinement = args.kink_refinement;
  options.density_exponent = args.density_exponent;
  options.slice = args.slice;
  options.slice_spacing = args.slice_spacing;
  options.density = make_density_options(args.density, input, args.input, "uniform");
  if (!args.feature_edges.empty()) options.feature_edges = read_feature_edges(args.feature_edges);
  options.progress = [show_progress](std::string_view stage, double fraction) {
    // The relaxation keeps both cores busy: the page-fault thread must not take one from it.
    if (stage != "pre-process") stop_prefault();
    if (show_progress) {
      fmt::print(stderr, "\r{:<12} {:5.1f}%", stage, 100.0 * fraction);
      std::fflush(stderr);
    }
    return true;
  };
  result = remesh(input, options);
  if (show_progress) fmt::print(stderr, "\r{:<20}\r", "");
  timings.insert(timings.end(), result.timings.begin(), result.timings.end());

  start = std::chrono::steady_clock::now();
  WriteOptions write_options;
  write_options.single_precision = args.single_precision;
  write_options.ascii = args.ascii;
  write_mesh(args.output, result.mesh, write_options);
  if (!args.write_features.empty()) write_feature_edges(args.write_features, result.feature_edges);
  timings.push_back({"write", seconds_since(start)});

  start = std::chrono::steady_clock::now();
  const Topology input_topology = input_topology_future.get();
  const Topology output_topology = compute_topology(result.mesh);
  const AngleStats angles = compute_angle_stats(result.mesh);
  std::optional<DistanceStats> distance;
  if (args.hausdorff) {
    DistanceOptions distance_options;
    distance_options.threads = args.threads;
    distance = surface_distance(result.mesh, input, distance_options);
  }
  timings.push_back({"evaluate", seconds_since(start)});

  const bool topology_ok = same_topology(input_topology, output_topology) &&
                           output_topology.degenerate_faces == 0 && output_topology.duplicate_faces == 0 &&
                           output_topology.oriented;
  const bool count_ok = result.mesh.num_vertices() == args.vertices;
  const RunSummary summary{args.input,     args.output,     input,  result,   timings,
                           input_topology, output_topology, angles, distance, topology_ok && count_ok};
  if (!args.quiet) print_summary(summary);
  for (const auto& warning : result.warnings) fmt::print(stderr, "isoremesh: warning: {}\n", warning);
  if (!args.report.empty()) write_json_report(args.report, summary);
  if (!count_ok) {
    fmt::print(stderr, "isoremesh: error: the result has {} vertices instead of {}\n",
               result.mesh.num_vertices(), args.vertices);
    return kExitFailure;
  }
  if (!topology_ok) {
    fmt::print(stderr, "isoremesh: error: the result does not have the input's topology\n");
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

Command add_remesh_command(CLI::App& parent) {
  auto args = std::make_shared<RemeshArgs>();
  Command command;
  CLI::App* app = parent.add_subcommand(
      "remesh",
      "Remesh INPUT into an isotropic mesh with exactly N vertices and the same topology, and write it to "
      "OUTPUT.\n"
      "Formats (by extension): .obj .off .ply .stl. Prints a summary of time per stage and quality.");
  app->add_option("input", args->input, "Input mesh: an orientable 2-manifold triangle mesh")->required();
  app->add_option("output", args->output, "Output mesh; written to a temporary file, then renamed")
      ->required();
  app->add_option("-n,--vertices", args->vertices, "Exact number of vertices of the result")
      ->required()
      ->check(CLI::PositiveNumber);
  app->add_option("--iterations", args->iterations,
                  "Relaxation iterations (paper: 100 Lloyd iterations); the last --odt-iterations of them "
                  "are ODT steps")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option(
         "--odt-iterations", args->odt_iterations,
         "Of the relaxation iterations, the last this many move each vertex to the optimal Delaunay "
         "triangulation position of its fan (circumcentres weighted by area and density) instead of its "
         "Lloyd centroid, which widens the angles; 0 = Lloyd throughout, as in the paper")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--seed", args->seed, "Seed of the random sampler: the same seed gives the same output")
      ->capture_default_str();
  app->add_option(
         "--threads", args->threads,
         "Worker threads for relaxation and evaluation (0 = all cores); the output does not depend on it")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option(
         "--features", args->features,
         "Keep sharp features: edges whose face normals differ by at least DEG degrees become creases "
         "(boundary edges always are); off by default")
      ->check(CLI::Range(0.0, 180.0));
  app->add_option(
         "--corner-angle", args->corner_angle,
         "Also make a corner where a feature line or boundary turns by more than DEG degrees; off by default")
      ->check(CLI::Range(0.0, 180.0));
  app->add_option_function<std::string>(
         "--kink-refinement",
         [args](const std::string& value) {
           const double f = parse_tolerance("--kink-refinement", value);
           if (f != 0.0 && f < 1.0)
             throw CLI::ValidationError("--kink-refinement",
                                        "expects 'off', 0 or a factor of at least 1: " + value);
           args->kink_refinement = f;
         },
         "Refine the spacing by up to this factor at feature-line kinks too narrow for a corner (a V tip), "
         "so that the line comes within the feature tolerance of the tip. Default with --features and the "
         "default feature tolerance: 16; otherwise off; 0 or 'off': off")
      ->type_name("F|off");
  app->add_option("--min-feature-length", args->min_feature_length,
                  "Ignore crease lines shorter than this fraction of the bounding-box diagonal (scan noise); "
                  "boundaries are always kept")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option_function<std::string>(
         "--feature-tolerance",
         [args](const std::string& value) {
           args->feature_tolerance = parse_tolerance("--feature-tolerance", value);
         },
         "Sample feature lines more densely where they bend (tight arcs, small holes), so that they deviate "
         "from the input's by at most T, a fraction of the bounding-box diagonal, with the surface next to "
         "them refined to match and graded out; turns of more than 60 degrees become corners unless "
         "--corner-angle is given. Default with --features: 0.0008 on the lines that uniform spacing would "
         "cut by more than 0.001 (small holes, fillet crossings), the others as in the paper, and turns "
         "become corners only "
         "where the surface on both sides keeps at least 30 degrees; a value given applies to all lines; 0 "
         "or 'off': uniform spacing as in the paper")
      ->type_name("T|off");
  app->add_option_function<std::string>(
         "--surface-tolerance",
         [args](const std::string& value) {
           args->surface_tolerance = parse_tolerance("--surface-tolerance", value);
         },
         "Raise the density where the surface bends so much (fillets, small rounds) that output edges of the "
         "budget spacing would sag from it by more than T, a fraction of the bounding-box diagonal (the "
         "sag of an edge of length h across curvature k is k*h^2/8, plus the input's own faceting), graded "
         "out gently; the vertex count stays N, so the rest gets slightly coarser. Default with --features: "
         "0.0014; without --features off; 0 or 'off': off")
      ->type_name("T|off");
  app->add_option(
         "--feature-edges", args->feature_edges,
         "Also keep these edges as features: a text file with one edge per line as two 0-based input "
         "vertex indices ('#' starts a comment)")
      ->check(CLI::ExistingFile);
  app->add_option(
      "--write-features", args->write_features,
      "Write the result's feature edges (creases and boundary) to this file, in the --feature-edges format");
  app->add_option(
         "--feature-relaxation", args->feature_relaxation,
         "How feature (crease and boundary) vertices move in relaxation: 'frozen' (they stay where "
         "resampling put them, as in the paper), 'line' (1D Lloyd along their input feature line) or "
         "'surface' (along the line, by the tangential part of their surface Voronoi cell's centroid). "
         "Feature vertices always stay exactly on their input line, in order; corners never move")
      ->capture_default_str()
      ->check(CLI::IsMember({"frozen", "line", "surface"}));
  add_density_options(app, args->density, "uniform");
  app->add_option(
         "--density-exponent", args->density_exponent,
         "Lloyd relaxation weights the Voronoi cells by density^E; 2 keeps the vertex density proportional "
         "to the density field (ALGORITHM.md §9)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option(
         "--relocation", args->relocation,
         "How relaxed vertices return onto the input: 'trace' (straightest paths, no memory) or 'patch' "
         "(the paper's mean-value-parametrised patches with a cache, bounded by --patch-cache-mb; slower); "
         "both give the same output for any --threads")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "patch"}));
  app->add_option(
         "--patch-cache-mb", args->patch_cache_mb,
         "With --relocation patch: cache memory in MiB above which the 20% least recently used patches "
         "are evicted")
      ->capture_default_str();
  app->add_flag(
      "--slice", args->slice,
      "Slice the input with a regular grid of planes before remeshing (for CAD tessellations with long "
      "skinny triangles; the surface is unchanged, the patches of relocation come out rounder)");
  app->add_option(
         "--slice-spacing", args->slice_spacing,
         "With --slice: the grid spacing as a multiple of the target edge length (from N and the area)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_option(
         "--pin-far", args->pin_far,
         "Error pins: at 10, 30, 50 and 70% of the Lloyd iterations, input vertices farther from the "
         "result than R edge lengths (thin tips that uniform relaxation cuts off, such as ears) get a "
         "nearby vertex moved onto them, which then stays within a quarter edge length; a pass that finds "
         "no such vertex is the last; 0 turns it off")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option(
         "--snap-far", args->snap_far,
         "Error snap: after the last Lloyd iteration, input vertices still farther from the result than "
         "R edge lengths (sharp rims and tips) get a nearby vertex moved exactly onto them, unless that "
         "folds a triangle, takes other input vertices farther away, or leaves an angle below "
         "--snap-min-angle after its neighbours are polished; 0 turns it off")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--snap-min-angle", args->snap_min_angle,
                  "Error snap: the smallest angle (degrees) the triangles at a snapped vertex must keep")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 59.9));
  app->add_option(
         "--gap-far", args->gap_far,
         "Gap repair: after the polish, triangles whose centroid or an edge midpoint lies farther from the "
         "input than R edge lengths (output edges spanning a notch or concavity) get one edge flipped or "
         "one vertex moved towards the input, if that keeps angles of at least --gap-min-angle, folds "
         "nothing and takes no input vertex farther away; then the same for input vertices the error "
         "snap could not take and for the centroids of input faces longer than the output edges; 0 "
         "turns it off")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--gap-min-angle", args->gap_min_angle,
                  "Gap repair: the smallest angle (degrees) the changed triangles must keep")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 59.9));
  app->add_option("--report", args->report, "Write a JSON report (timings, counts, quality) to this file");
  app->add_flag("--hausdorff", args->hausdorff,
                "Also measure the two-sided Hausdorff distance to the input (Metro-style sampling)");
  app->add_flag("--single-precision", args->single_precision, "Write coordinates as 32-bit floats");
  app->add_flag("--ascii", args->ascii, "Write PLY and STL as text instead of binary");
  app->add_flag("--triangulate", args->triangulate,
                "Fan-triangulate input polygons instead of rejecting them");
  app->add_flag("-q,--quiet", args->quiet, "Print nothing but errors and warnings");
  command.app = app;
  command.run = [args] { return run_remesh(*args); };
  return command;
}

}  // namespace isoremesh::cli
