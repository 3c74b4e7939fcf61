#include "report.h"

#include <fmt/core.h>
#include <sys/resource.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "isoremesh/errors.h"
#include "isoremesh/io.h"

namespace isoremesh::cli {

namespace {
std::string topology_line(const Topology& t) {
  return fmt::format("{} component{}, genus {}, {} boundary loop{}", t.components,
                     t.components == 1 ? "" : "s", t.genus, t.boundary_loops,
                     t.boundary_loops == 1 ? "" : "s");
}

// Peak resident set size of this process so far: read, remesh, write and evaluation (Linux reports
// ru_maxrss in KiB). 0 when the system does not tell.
double peak_rss_mib() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}
}  // namespace

void print_summary(const RunSummary& s) {
  const auto& r = s.result;
  fmt::print("isoremesh: {} -> {}\n", s.input_path, s.output_path);
  fmt::print("  input    {:>9} vertices {:>9} faces   {}\n", s.input.num_vertices(), s.input.num_faces(),
             topology_line(s.input_topology));
  fmt::print("  output   {:>9} vertices {:>9} faces   {}\n", r.mesh.num_vertices(), r.mesh.num_faces(),
             topology_line(s.output_topology));
  double total = 0.0;
  std::string stages;
  for (const auto& t : s.timings) {
    stages += fmt::format("{} {:.3f}  ", t.stage, t.seconds);
    total += t.seconds;
  }
  fmt::print("  time     {:.3f} s   ({})\n", total, stages.substr(0, stages.size() - 2));
  fmt::print("  memory   peak resident {:.1f} MiB\n", peak_rss_mib());
  fmt::print(
      "  quality  avg min angle {:.2f} deg   min angle {:.2f} deg   max angle {:.2f} deg   < 30 deg "
      "{:.2f}%\n",
      s.angles.avg_min_angle_deg, s.angles.min_angle_deg, s.angles.max_angle_deg,
      100.0 * s.angles.share_min_below_30);
  fmt::print("           valence 6: {:.1f}%\n", 100.0 * s.angles.share_valence_6);
  if (s.distance) {
    fmt::print(
        "  distance Hausdorff {:.3e} of the bbox diagonal (Metro box {:.3e}), mean {:.3e}, rms {:.3e}\n",
        s.distance->relative_hausdorff, s.distance->metro_relative_hausdorff,
        s.distance->mean / s.distance->diagonal, s.distance->rms / s.distance->diagonal);
  }
  if (r.resample.backbones > 0)
    fmt::print("  features {} backbones ({} open), {} corners, {} feature vertices, {} feature edges\n",
               r.resample.backbones, r.resample.open_backbones, r.resample.corners, r.feature_vertices,
               r.feature_edges.size());
  if (r.density.mode != DensityMode::uniform)
    fmt::print(
        "  density  {} : min {:.3g}  p5 {:.3g}  median {:.3g}  p95 {:.3g}  max {:.3g}  (max/min {:.3g})\n",
        r.density.mode == DensityMode::curvature ? "curvature" : "user", r.density.min, r.density.p05,
        r.density.p50, r.density.p95, r.density.max, r.density.ratio());
  if (r.slice.enabled)
    fmt::print("  slice    {} faces -> {}, {} vertices -> {}, {} edges cut, grid spacing {:.4g}\n",
               r.slice.faces_before, r.slice.faces_after, r.slice.vertices_before, r.slice.vertices_after,
               r.slice.edges_cut, r.slice.spacing);
  fmt::print("  resample {} samples, {} original vertices removed, {} kept, {} budget removals, {} flips\n",
             r.resample.surface_samples, r.resample.old_vertices_removed, r.resample.old_vertices_kept,
             r.resample.budget_removals, r.resample.flips);
  fmt::print(
      "  relax    {} iterations, {} moves, {} refused, {} flips, {} pinned, {} snapped, {} gap flips, {} gap "
      "moves, last mean step "
      "{:.2e} "
      "edge\n",
      r.relax.iterations, r.relax.moves, r.relax.skipped, r.relax.flips, r.relax.pinned, r.relax.snapped,
      r.relax.gap_flips, r.relax.gap_moves, r.relax.mean_step);
  std::string phases;
  for (const auto& p : r.relax.phases)
    if (p.seconds > 0.0) phases += fmt::format("{} {:.3f}  ", p.stage, p.seconds);
  if (!phases.empty()) fmt::print("           time: {}\n", phases.substr(0, phases.size() - 2));
  if (r.relax.feature_movable > 0)
    fmt::print("  features {} of {} feature vertices moved along their lines ({} moves)\n",
               r.relax.feature_movable, r.feature_vertices, r.relax.feature_moves);
  if (r.relax.relocation == RelocationMethod::patch && r.relax.cache_hits + r.relax.cache_misses > 0) {
    const std::size_t lookups = r.relax.cache_hits + r.relax.cache_misses;
    fmt::print(
        "  patches  {} hits, {} misses ({:.1f}% hit), {} evictions, peak {:.1f} MiB, {} failed\n",
        r.relax.cache_hits, r.relax.cache_misses,
        lookups > 0 ? 100.0 * static_cast<double>(r.relax.cache_hits) / static_cast<double>(lookups) : 0.0,
        r.relax.cache_evictions, static_cast<double>(r.relax.cache_peak_bytes) / (1024.0 * 1024.0),
        r.relax.patch_failures);
  }
  fmt::print("  result   {}\n", s.ok ? "ok: exact vertex count and the input's topology" : "FAILED");
}

void write_json_report(const std::string& path, const RunSummary& s) {
  using nlohmann::json;
  const auto& r = s.result;
  auto finite = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  json j;
  j["input"] = {{"path", s.input_path},
                {"vertices", s.input.num_vertices()},
                {"faces", s.input.num_faces()},
                {"components", s.input_topology.components},
                {"genus", s.input_topology.genus},
                {"boundary_loops", s.input_topology.boundary_loops}};
  j["output"] = {{"path", s.output_path},
                 {"vertices", r.mesh.num_vertices()},
                 {"faces", r.mesh.num_faces()},
                 {"components", s.output_topology.components},
                 {"genus", s.output_topology.genus},
                 {"boundary_loops", s.output_topology.boundary_loops}};
  json timings = json::object();
  double total = 0.0;
  for (const auto& t : s.timings) {
    timings[t.stage] = t.seconds;
    total += t.seconds;
  }
  timings["total"] = total;
  j["timings_seconds"] = timings;
  j["peak_rss_mib"] = peak_rss_mib();
  json histogram = json::object();
  for (const auto& [valence, count] : s.angles.valence_histogram) histogram[std::to_string(valence)] = count;
  j["quality"] = {{"avg_min_angle_deg", finite(s.angles.avg_min_angle_deg)},
                  {"min_angle_deg", finite(s.angles.min_angle_deg)},
                  {"max_angle_deg", finite(s.angles.max_angle_deg)},
                  {"share_min_angle_below_30", finite(s.angles.share_min_below_30)},
                  {"share_valence_6", finite(s.angles.share_valence_6)},
                  {"valence_histogram", histogram}};
  if (s.distance) {
    j["distance"] = {{"hausdorff", s.distance->hausdorff},
                     {"relative_hausdorff", s.distance->relative_hausdorff},
                     {"metro_relative_hausdorff", s.distance->metro_relative_hausdorff},
                     {"mean", s.distance->mean},
                     {"rms", s.distance->rms},
                     {"diagonal", s.distance->diagonal}};
  }
  j["features"] = {{"backbones", r.resample.backbones},
                   {"open_backbones", r.resample.open_backbones},
                   {"corners", r.resample.corners},
                   {"feature_vertices", r.feature_vertices},
                   {"feature_edges", r.feature_edges.size()}};
  j["density"] = {{"mode", r.density.mode == DensityMode::curvature ? "curvature"
                           : r.density.mode == DensityMode::user    ? "user"
                                                                    : "uniform"},
                  {"vertices", r.density.vertices},
                  {"min", r.density.min},
                  {"max", r.density.max},
                  {"mean", r.density.mean},
                  {"ratio", r.density.ratio()},
                  {"percentiles",
                   {{"5", r.density.p05},
                    {"25", r.density.p25},
                    {"50", r.density.p50},
                    {"75", r.density.p75},
                    {"95", r.density.p95}}}};
  if (r.slice.enabled) {
    j["slice"] = {{"spacing", r.slice.spacing},
                  {"faces_before", r.slice.faces_before},
                  {"faces_after", r.slice.faces_after},
                  {"vertices_before", r.slice.vertices_before},
                  {"vertices_after", r.slice.vertices_after},
                  {"edges_cut", r.slice.edges_cut}};
  }
  j["resample"] = {{"surface_samples", r.resample.surface_samples},
                   {"feature_samples", r.resample.feature_samples},
                   {"old_vertices_removed", r.resample.old_vertices_removed},
                   {"old_vertices_kept", r.resample.old_vertices_kept},
                   {"budget_removals", r.resample.budget_removals},
                   {"flips", r.resample.flips}};
  j["relax"] = {{"iterations", r.relax.iterations},
                {"moves", r.relax.moves},
                {"refused", r.relax.skipped},
                {"pinned", r.relax.pinned},
                {"pin_passes", r.relax.pin_passes},
                {"snapped", r.relax.snapped},
                {"gap_flips", r.relax.gap_flips},
                {"gap_moves", r.relax.gap_moves},
                {"flips", r.relax.flips},
                {"last_mean_step_over_edge", r.relax.mean_step},
                {"relocation", r.relax.relocation == RelocationMethod::patch ? "patch" : "trace"},
                {"feature_vertices_movable", r.relax.feature_movable},
                {"feature_moves", r.relax.feature_moves}};
  json phases = json::object();
  for (const auto& p : r.relax.phases) phases[p.stage] = p.seconds;
  j["relax"]["phases_seconds"] = phases;
  if (r.relax.relocation == RelocationMethod::patch) {
    j["relax"]["patch_cache"] = {{"hits", r.relax.cache_hits},
                                 {"misses", r.relax.cache_misses},
                                 {"evictions", r.relax.cache_evictions},
                                 {"peak_bytes", r.relax.cache_peak_bytes},
                                 {"failed_patches", r.relax.patch_failures}};
  }
  j["warnings"] = r.warnings;
  j["same_topology"] = same_topology(s.input_topology, s.output_topology);
  j["ok"] = s.ok;

  // Written like meshes: to a temporary file beside the target, renamed when complete.
  write_text_file(path, j.dump(2) + '\n');
}

}  // namespace isoremesh::cli
