// The pipeline of the paper (Figure 1): input -> reference mesh (pre-processing, read-only
// afterwards) -> resampled mesh -> relaxed mesh. The stages never call each other; this file
// calls them in order and hands each one's result to the next.
#include "isoremesh/remesh.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>

#include "isoremesh/errors.h"
#include "isoremesh/validate.h"
#include "preprocess/preprocess.h"
#include "relax/lloyd.h"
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
  if (!(options.density_exponent >= 0.0)) throw InvalidOptions("the density exponent must be non-negative");
  RemeshResult result;
  StageClock clock(result.timings);

  TriangleMesh mesh = input;
  const ValidationReport validation = validate_mesh(mesh, options.input_name);
  result.warnings = validation.warnings;
  clock.done("validate");

  report_progress(options, "pre-process", 0.0);
  PreprocessOptions preprocess_options;
  preprocess_options.features.angle_deg = options.feature_angle_deg;
  preprocess_options.features.user_edges = options.feature_edges;
  preprocess_options.features.corner_angle_deg = options.corner_angle_deg;
  const ReferenceMesh reference = preprocess(mesh, preprocess_options, options.input_name);
  clock.done("pre-process");

  report_progress(options, "resample", 0.0);
  ResampleOptions resample_options;
  resample_options.target_vertices = options.target_vertices;
  resample_options.seed = options.seed;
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
  result.relax.mean_step = relax_stats.mean_step_over_edge;
  clock.done("relax");

  result.mesh = evolving.to_triangle_mesh();
  result.surface_points.resize(evolving.refs.size());
  for (std::size_t v = 0; v < evolving.refs.size(); ++v) {
    result.surface_points[v] = evolving.refs[v];
    result.surface_points[v].face = reference.input_face[evolving.refs[v].face];
  }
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
