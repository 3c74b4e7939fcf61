// `isoremesh stats MESH [--ref REF] [--json]`: counts, topology, triangle quality and valences of
// a mesh (Table 1's Min∠, Avg∠ and <30°), and with a reference the Metro-style two-sided
// Hausdorff distance and a topology comparison. Reports on any mesh it can parse, broken or not.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "isoremesh/errors.h"
#include "isoremesh/features.h"
#include "isoremesh/io.h"
#include "isoremesh/metrics.h"

namespace isoremesh::cli {

namespace {

using nlohmann::json;

struct StatsArgs {
  std::string mesh;
  std::string reference;
  bool json = false;
  double features = -1.0;
  double corner_angle = -1.0;
};

// The feature skeleton of one mesh, and with a reference how well the mesh keeps its features.
struct FeatureReport {
  std::optional<FeatureSkeletonInfo> skeleton;  // empty if the mesh is not a valid manifold
  std::string error;
};

FeatureReport features_of(const TriangleMesh& mesh, const StatsArgs& args) {
  FeatureReport report;
  FeatureDetection detection;
  detection.angle_deg = args.features;
  detection.corner_angle_deg = args.corner_angle;
  try {
    report.skeleton = extract_feature_skeleton(mesh, detection);
  } catch (const Error& e) {
    report.error = e.what();
  }
  return report;
}

struct FeatureComparison {
  double distance = 0.0;         // reference feature edges -> mesh feature edges
  std::size_t corners_kept = 0;  // reference corners found at exactly their position in the mesh
  std::size_t corners = 0;
};

FeatureComparison compare_features(const TriangleMesh& mesh, const FeatureSkeletonInfo& mesh_features,
                                   const TriangleMesh& reference,
                                   const FeatureSkeletonInfo& reference_features) {
  FeatureComparison c;
  c.distance = feature_edge_distance(reference, reference_features.edges, mesh, mesh_features.edges);
  std::vector<Vec3> positions = mesh.positions;
  auto less = [](const Vec3& a, const Vec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
  };
  std::sort(positions.begin(), positions.end(), less);
  c.corners = reference_features.corners.size();
  for (Index v : reference_features.corners)
    if (std::binary_search(positions.begin(), positions.end(), reference.positions[v], less))
      ++c.corners_kept;
  return c;
}

json to_json(const FeatureReport& r) {
  if (!r.skeleton) return {{"error", r.error}};
  std::size_t closed = 0;
  for (const auto& b : r.skeleton->backbones) closed += b.closed ? 1 : 0;
  return {{"backbones", r.skeleton->backbones.size()},
          {"open_backbones", r.skeleton->open_backbones},
          {"closed_backbones", closed},
          {"corners", r.skeleton->corners.size()},
          {"feature_edges", r.skeleton->edges.size()}};
}

void print_features(const FeatureReport& r, const std::string& label) {
  if (!r.skeleton) {
    fmt::print("features ({}): not available: {}\n", label, r.error);
    return;
  }
  std::size_t closed = 0;
  for (const auto& b : r.skeleton->backbones) closed += b.closed ? 1 : 0;
  fmt::print("features ({}): {} backbones ({} open, {} closed), {} corners, {} feature edges\n", label,
             r.skeleton->backbones.size(), r.skeleton->open_backbones, closed, r.skeleton->corners.size(),
             r.skeleton->edges.size());
}

struct MeshReport {
  std::string path;
  Topology topology;
  AngleStats angles;
  double bbox_diagonal = 0.0;
};

double bbox_diagonal(const TriangleMesh& mesh) {
  // Over the finite vertices that some in-range face references, as the shared corpus defines it.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Vec3 lo{kInf, kInf, kInf};
  Vec3 hi{-kInf, -kInf, -kInf};
  bool any = false;
  const std::size_t nv = mesh.num_vertices();
  for (const Triangle& t : mesh.faces) {
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv) continue;
    for (const Index v : t) {
      const Vec3& p = mesh.positions[v];
      if (!is_finite(p)) continue;
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      any = true;
    }
  }
  return any ? norm(hi - lo) : 0.0;
}

MeshReport analyse(const std::string& path, const TriangleMesh& mesh) {
  return {path, compute_topology(mesh), compute_angle_stats(mesh), bbox_diagonal(mesh)};
}

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json to_json(const MeshReport& r) {
  const Topology& t = r.topology;
  const AngleStats& a = r.angles;
  json histogram = json::object();
  for (const auto& [valence, count] : a.valence_histogram) histogram[std::to_string(valence)] = count;
  return {{"path", r.path},
          {"vertices", t.vertices},
          {"referenced_vertices", t.referenced_vertices},
          {"unreferenced_vertices", t.unreferenced_vertices},
          {"nonfinite_vertices", t.nonfinite_vertices},
          {"faces", t.faces},
          {"edges", t.edges},
          {"degenerate_faces", t.degenerate_faces},
          {"repeated_index_faces", t.repeated_index_faces},
          {"duplicate_faces", t.duplicate_faces},
          {"invalid_faces", t.invalid_faces},
          {"components", t.components},
          {"boundary_loops", t.boundary_loops},
          {"boundary_edges", t.boundary_edges},
          {"euler_characteristic", t.euler_characteristic},
          {"genus", t.genus >= 0 ? json(t.genus) : json(nullptr)},
          {"edge_manifold", t.edge_manifold},
          {"vertex_manifold", t.vertex_manifold},
          {"non_manifold_edges", t.non_manifold_edges},
          {"non_manifold_vertices", t.non_manifold_vertices},
          {"oriented", t.oriented},
          {"orientable", t.orientable},
          {"inconsistent_edges", t.inconsistent_edges},
          {"component_genus", t.component_genus},
          {"component_boundary_loops", t.component_boundary_loops},
          {"component_euler_characteristic", t.component_euler_characteristic},
          {"component_faces", t.component_faces},
          {"component_vertices", t.component_vertices},
          {"bbox_diagonal", r.bbox_diagonal},
          {"min_angle_deg", number(a.min_angle_deg)},
          {"max_angle_deg", number(a.max_angle_deg)},
          {"avg_min_angle_deg", number(a.avg_min_angle_deg)},
          {"share_min_angle_below_30", number(a.share_min_below_30)},
          {"share_min_angle_below_10", number(a.share_min_below_10)},
          {"share_valence_6", number(a.share_valence_6)},
          {"valence_histogram", histogram},
          {"angle_measured_faces", a.measured_faces},
          {"angle_skipped_faces", a.skipped_faces}};
}

json to_json(const DistanceStats& d, double seconds) {
  return {{"hausdorff", number(d.hausdorff)},
          {"forward_max", number(d.forward_max)},
          {"backward_max", number(d.backward_max)},
          {"mean", number(d.mean)},
          {"rms", number(d.rms)},
          {"forward_mean", number(d.forward_mean)},
          {"backward_mean", number(d.backward_mean)},
          {"forward_rms", number(d.forward_rms)},
          {"backward_rms", number(d.backward_rms)},
          {"reference_diagonal", number(d.diagonal)},
          {"relative_hausdorff", number(d.relative_hausdorff)},
          {"metro_diagonal", number(d.metro_diagonal)},
          {"metro_relative_hausdorff", number(d.metro_relative_hausdorff)},
          {"forward_samples", d.forward_samples},
          {"backward_samples", d.backward_samples},
          {"seconds", seconds}};
}

// --- human-readable table ------------------------------------------------------------------------

std::string yes_no(bool ok, std::size_t bad, const char* what) {
  return ok ? "yes" : fmt::format("no ({} {})", bad, what);
}

std::string percent(double share) {
  return std::isfinite(share) ? fmt::format("{:.2f} %", 100.0 * share) : "-";
}
std::string degrees(double deg) { return std::isfinite(deg) ? fmt::format("{:.2f}°", deg) : "-"; }
std::string genus_text(const Topology& t) { return t.genus >= 0 ? std::to_string(t.genus) : "undefined"; }

// Share of referenced vertices whose valence lies in [lo, hi].
std::string valence_share(const AngleStats& a, int lo, int hi) {
  std::size_t total = 0;
  std::size_t in_range = 0;
  for (const auto& [valence, count] : a.valence_histogram) {
    total += count;
    if (valence >= lo && valence <= hi) in_range += count;
  }
  return total == 0 ? "-" : percent(static_cast<double>(in_range) / static_cast<double>(total));
}

struct Row {
  std::string label;
  std::vector<std::string> values;
};

std::vector<Row> mesh_rows(const std::vector<const MeshReport*>& reports) {
  std::vector<Row> rows;
  auto add = [&](std::string label, auto&& value_of) {
    Row row{std::move(label), {}};
    for (const MeshReport* r : reports) row.values.push_back(value_of(*r));
    rows.push_back(std::move(row));
  };
  add("vertices", [](const MeshReport& r) { return std::to_string(r.topology.vertices); });
  add("  unreferenced", [](const MeshReport& r) { return std::to_string(r.topology.unreferenced_vertices); });
  add("  non-finite", [](const MeshReport& r) { return std::to_string(r.topology.nonfinite_vertices); });
  add("faces", [](const MeshReport& r) { return std::to_string(r.topology.faces); });
  add("  degenerate", [](const MeshReport& r) { return std::to_string(r.topology.degenerate_faces); });
  add("  duplicate", [](const MeshReport& r) { return std::to_string(r.topology.duplicate_faces); });
  add("  invalid index", [](const MeshReport& r) { return std::to_string(r.topology.invalid_faces); });
  add("edges", [](const MeshReport& r) { return std::to_string(r.topology.edges); });
  add("components", [](const MeshReport& r) { return std::to_string(r.topology.components); });
  add("boundary loops", [](const MeshReport& r) { return std::to_string(r.topology.boundary_loops); });
  add("Euler characteristic",
      [](const MeshReport& r) { return std::to_string(r.topology.euler_characteristic); });
  add("genus", [](const MeshReport& r) { return genus_text(r.topology); });
  add("edge-manifold", [](const MeshReport& r) {
    return yes_no(r.topology.edge_manifold, r.topology.non_manifold_edges, "edges");
  });
  add("vertex-manifold", [](const MeshReport& r) {
    return yes_no(r.topology.vertex_manifold, r.topology.non_manifold_vertices, "vertices");
  });
  add("oriented", [](const MeshReport& r) {
    return yes_no(r.topology.oriented, r.topology.inconsistent_edges, "edges");
  });
  add("orientable", [](const MeshReport& r) { return std::string(r.topology.orientable ? "yes" : "no"); });
  add("bbox diagonal", [](const MeshReport& r) { return fmt::format("{:.6g}", r.bbox_diagonal); });
  add("min angle (Min∠)", [](const MeshReport& r) { return degrees(r.angles.min_angle_deg); });
  add("avg min angle (Avg∠)", [](const MeshReport& r) { return degrees(r.angles.avg_min_angle_deg); });
  add("max angle", [](const MeshReport& r) { return degrees(r.angles.max_angle_deg); });
  add("min angle < 30°", [](const MeshReport& r) { return percent(r.angles.share_min_below_30); });
  add("min angle < 10°", [](const MeshReport& r) { return percent(r.angles.share_min_below_10); });
  add("valence <= 3", [](const MeshReport& r) { return valence_share(r.angles, 0, 3); });
  for (int v = 4; v <= 8; ++v)
    add(fmt::format("valence {}", v), [v](const MeshReport& r) { return valence_share(r.angles, v, v); });
  add("valence >= 9",
      [](const MeshReport& r) { return valence_share(r.angles, 9, std::numeric_limits<int>::max()); });
  return rows;
}

// Display width of a UTF-8 string (the table has a few non-ASCII symbols).
std::size_t width(const std::string& s) {
  std::size_t n = 0;
  for (const char c : s)
    if ((static_cast<unsigned char>(c) & 0xC0U) != 0x80U) ++n;
  return n;
}

std::string pad(const std::string& s, std::size_t w) {
  return s + std::string(w > width(s) ? w - width(s) : 0, ' ');
}
std::string pad_left(const std::string& s, std::size_t w) {
  return std::string(w > width(s) ? w - width(s) : 0, ' ') + s;
}

void print_table(const std::vector<std::string>& header, const std::vector<Row>& rows) {
  std::size_t label_width = 0;
  std::vector<std::size_t> widths(header.size(), 0);
  for (std::size_t c = 0; c < header.size(); ++c) widths[c] = width(header[c]);
  for (const Row& row : rows) {
    label_width = std::max(label_width, width(row.label));
    for (std::size_t c = 0; c < row.values.size(); ++c) widths[c] = std::max(widths[c], width(row.values[c]));
  }
  std::string line = pad("", label_width);
  for (std::size_t c = 0; c < header.size(); ++c) line += "  " + pad_left(header[c], widths[c]);
  fmt::print("{}\n", line);
  for (const Row& row : rows) {
    line = pad(row.label, label_width);
    for (std::size_t c = 0; c < row.values.size(); ++c) line += "  " + pad_left(row.values[c], widths[c]);
    fmt::print("{}\n", line);
  }
}

std::string distance_text(double d, double diagonal) {
  if (!std::isfinite(d)) return "inf";
  if (diagonal > 0.0) return fmt::format("{:.6g}  ({:.4f} e-3 diag)", d, 1e3 * d / diagonal);
  return fmt::format("{:.6g}", d);
}

void print_distance(const DistanceStats& d, double seconds, bool same) {
  const double diag = d.diagonal;
  std::vector<Row> rows{
      {"Hausdorff", {distance_text(d.hausdorff, diag)}},
      {"  / Metro box diagonal",
       {std::isfinite(d.metro_relative_hausdorff)
            ? fmt::format("{:.4f} e-3", 1e3 * d.metro_relative_hausdorff)
            : "-"}},
      {"  mesh -> reference", {distance_text(d.forward_max, diag)}},
      {"  reference -> mesh", {distance_text(d.backward_max, diag)}},
      {"mean", {distance_text(d.mean, diag)}},
      {"rms", {distance_text(d.rms, diag)}},
      {"samples", {fmt::format("{} + {}", d.forward_samples, d.backward_samples)}},
      {"time", {fmt::format("{:.3f} s", seconds)}},
      {"same topology", {same ? "yes" : "no"}},
  };
  std::size_t label_width = 0;
  for (const Row& row : rows) label_width = std::max(label_width, width(row.label));
  fmt::print("\ndistance (relative to the reference's bbox diagonal {:.6g})\n", diag);
  for (const Row& row : rows) fmt::print("{}  {}\n", pad(row.label, label_width), row.values[0]);
}

int run_stats(const StatsArgs& args) {
  // Polygons are fan-triangulated so that any parsable file can be reported on.
  ReadOptions read_options;
  read_options.triangulate_polygons = true;
  const TriangleMesh mesh = read_mesh(args.mesh, read_options);
  const MeshReport mesh_report = analyse(args.mesh, mesh);

  std::optional<MeshReport> reference_report;
  std::optional<DistanceStats> distance;
  double seconds = 0.0;
  if (!args.reference.empty()) {
    const TriangleMesh reference = read_mesh(args.reference, read_options);
    reference_report = analyse(args.reference, reference);
    const auto start = std::chrono::steady_clock::now();
    distance = surface_distance(mesh, reference);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const bool same = reference_report && same_topology(mesh_report.topology, reference_report->topology);

  const bool want_features = args.features >= 0.0 || args.corner_angle >= 0.0;
  std::optional<FeatureReport> mesh_features, reference_features;
  std::optional<FeatureComparison> feature_comparison;
  if (want_features) {
    mesh_features = features_of(mesh, args);
    if (!args.reference.empty()) {
      const TriangleMesh reference = read_mesh(args.reference, read_options);
      reference_features = features_of(reference, args);
      if (mesh_features->skeleton && reference_features->skeleton)
        feature_comparison =
            compare_features(mesh, *mesh_features->skeleton, reference, *reference_features->skeleton);
    }
  }

  if (args.json) {
    json j;
    j["mesh"] = to_json(mesh_report);
    if (reference_report) {
      j["reference"] = to_json(*reference_report);
      j["distance"] = to_json(*distance, seconds);
      j["same_topology"] = same;
    }
    if (mesh_features) j["mesh"]["features"] = to_json(*mesh_features);
    if (reference_features) j["reference"]["features"] = to_json(*reference_features);
    if (feature_comparison) {
      const double diag = distance ? distance->diagonal : 0.0;
      j["feature_distance"] = {{"distance", number(feature_comparison->distance)},
                               {"relative", number(diag > 0.0 ? feature_comparison->distance / diag
                                                              : std::numeric_limits<double>::quiet_NaN())},
                               {"reference_corners", feature_comparison->corners},
                               {"reference_corners_kept", feature_comparison->corners_kept}};
    }
    fmt::print("{}\n", j.dump(2));
    return kExitOk;
  }

  std::vector<const MeshReport*> reports{&mesh_report};
  std::vector<std::string> header{"mesh"};
  if (reference_report) {
    reports.push_back(&*reference_report);
    header.emplace_back("reference");
  }
  fmt::print("mesh       {}\n", args.mesh);
  if (reference_report) fmt::print("reference  {}\n", args.reference);
  fmt::print("\n");
  print_table(header, mesh_rows(reports));
  if (distance) print_distance(*distance, seconds, same);
  if (mesh_features) {
    fmt::print("\n");
    print_features(*mesh_features, "mesh");
  }
  if (reference_features) print_features(*reference_features, "reference");
  if (feature_comparison) {
    const double diag = distance ? distance->diagonal : 0.0;
    fmt::print("feature distance reference -> mesh: {}\n", distance_text(feature_comparison->distance, diag));
    fmt::print("reference corners kept exactly: {} of {}\n", feature_comparison->corners_kept,
               feature_comparison->corners);
  }
  return kExitOk;
}

}  // namespace

Command add_stats_command(CLI::App& parent) {
  auto args = std::make_shared<StatsArgs>();
  Command command;
  CLI::App* app = parent.add_subcommand("stats",
                                        "Report counts, topology, manifoldness, triangle quality (Min∠, "
                                        "Avg∠, share under 30°) and valences of MESH.\n"
                                        "With --ref, also the two-sided Hausdorff, mean and RMS distance to "
                                        "REF (Metro-style sampling) and whether\n"
                                        "both have the same topology. Broken meshes are reported on, not "
                                        "rejected; polygons are fan-triangulated.");
  app->add_option("mesh", args->mesh, "Mesh to measure (.obj .off .ply .stl)")->required();
  app->add_option("--ref", args->reference,
                  "Reference mesh to measure the distance to (e.g. the remesher's input)");
  app->add_flag("--json", args->json, "Print a JSON object instead of a table");
  app->add_option(
         "--features", args->features,
         "Also report the feature skeleton (creases of at least DEG degrees, and the boundary); with --ref, "
         "the distance from the reference's feature edges to the mesh's and how many reference corners "
         "the mesh keeps exactly")
      ->check(CLI::Range(0.0, 180.0));
  app->add_option("--corner-angle", args->corner_angle,
                  "With --features: feature lines turning by more than DEG degrees make corners")
      ->check(CLI::Range(0.0, 180.0));
  command.app = app;
  command.run = [args] { return run_stats(*args); };
  return command;
}

}  // namespace isoremesh::cli
