// Relaxation benchmark (paper §5, ALGORITHM.md §9, §13): prepares the evolving mesh once
// (pre-processing and resampling as the pipeline does), then times relax() alone with the given
// options, and reports quality, CPU time and a fingerprint of the result (to compare thread counts).
// Usage: bench_relax_bench MESH -n N [--threads T] [--iterations K] [--repeat R]
//        [--set key=value]... [--features DEG] [--seed S] [--hausdorff] [--out FILE] [--worst K] [--steps]
// --set keys: omega, ordering (jacobi|colored), fallback (0|1), exponent, flips (0|1), sliver, polish, pin,
// snap, snap_angle, snap_move_angle, snap_polish, snap_gain.
#include <fmt/format.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/io.h"
#include "isoremesh/metrics.h"
#include "isoremesh/validate.h"
#include "preprocess/preprocess.h"
#include "relax/lloyd.h"
#include "relax/ring_flattening.h"
#include "relax/voronoi_cell.h"
#include "resample/resample.h"

namespace {

using namespace isoremesh;

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::uint64_t fingerprint(const EvolvingMesh& e) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  };
  for (const SurfacePoint& p : e.refs) {
    mix(&p.face, sizeof(p.face));
    mix(p.bary.data(), sizeof(p.bary));
  }
  for (const Triangle& t : e.mesh.triangles()) mix(t.data(), sizeof(t));
  return h;
}

bool set_option(RelaxOptions& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
  if (key == "exponent") {
    o.density_exponent = std::stod(value);
  } else if (key == "omega") {
    o.over_relaxation = std::stod(value);
  } else if (key == "ordering") {
    o.ordering = value == "jacobi" ? RelaxOrdering::jacobi : RelaxOrdering::colored;
  } else if (key == "sliver") {
    o.sliver_guard_deg = std::stod(value);
  } else if (key == "polish") {
    o.polish_below_deg = std::stod(value);
  } else if (key == "pin") {
    o.pin_far_ratio = std::stod(value);
  } else if (key == "pin_tether") {
    o.pin_tether = std::stod(value);
  } else if (key == "pin_angle") {
    o.pin_min_angle_deg = std::stod(value);
  } else if (key == "snap") {
    o.snap_far_ratio = std::stod(value);
  } else if (key == "snap_angle") {
    o.snap_min_angle_deg = std::stod(value);
  } else if (key == "snap_gain") {
    o.snap_gain = std::stod(value);
  } else if (key == "snap_polish") {
    o.snap_polish_deg = std::stod(value);
  } else if (key == "snap_share") {
    o.snap_max_share = std::stod(value);
  } else if (key == "snap_move_angle") {
    o.snap_move_angle_deg = std::stod(value);
  } else if (key == "fallback") {
    o.ring_centroid_fallback = value != "0";
  } else if (key == "flips") {
    o.flip_between_iterations = value != "0";
  } else {
    return false;
  }
  return true;
}

// Why a vertex of a bad triangle does not move: its ring, flattening and cell.
void diagnose(const EvolvingMesh& e, const ReferenceMesh& r, Index v) {
  const HalfedgeMesh& m = e.mesh;
  std::vector<Vec3> ring;
  std::vector<std::uint8_t> clip;
  m.for_each_outgoing(v, [&](Index h) {
    ring.push_back(e.positions[m.to_vertex(h)]);
    clip.push_back(m.is_feature_edge(m.next(h)) || m.is_boundary_edge(m.next(h)) ? 1 : 0);
  });
  relaxation::FlatRing flat;
  const bool ok = relaxation::flatten_ring(e.positions[v], ring, flat);
  std::string status = "flatten failed";
  if (ok) {
    relaxation::CellWorkspace work;
    const auto cell = relaxation::weighted_cell_centroid(flat, 1.0, {}, clip, work);
    const char* names[] = {"ok", "degenerate", "self-intersecting", "no mass"};
    status = fmt::format("cell {} |c|={:.3g}", names[static_cast<int>(cell.status)],
                         relaxation::norm(cell.centroid));
  }
  double mean = 0.0;
  for (const Vec3& p : ring) mean += norm(p - e.positions[v]);
  mean /= static_cast<double>(ring.size());
  // Spread of the reference normals under the ring: how curved R is at the scale of the ring.
  double min_dot = 1.0;
  const Vec3 n0 = r.face_normals[e.refs[v].face];
  m.for_each_outgoing(
      v, [&](Index h) { min_dot = std::min(min_dot, dot(n0, r.face_normals[e.refs[m.to_vertex(h)].face])); });
  fmt::print(
      "    v{}: valence {} boundary {} feature-valence {} total angle {:.3f} mean spoke {:.3g} min normal "
      "dot {:.2f}: {}\n",
      v, ring.size(), m.is_boundary_vertex(v), m.feature_valence(v), ok ? flat.total_angle : 0.0, mean,
      min_dot, status);
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  std::size_t target = 0;
  int repeat = 3;
  int worst = 0;
  double feature_angle = -1.0;
  bool hausdorff = false;
  bool step_histogram = false;
  std::uint64_t seed = 1;
  std::string out;
  RelaxOptions options;
  std::vector<int> thread_counts;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw InvalidOptions("missing value after " + a);
      return argv[++i];
    };
    if (a == "-n") {
      target = std::stoul(next());
    } else if (a == "--threads") {
      thread_counts.push_back(std::stoi(next()));
    } else if (a == "--iterations") {
      options.iterations = std::stoi(next());
    } else if (a == "--repeat") {
      repeat = std::stoi(next());
    } else if (a == "--set") {
      const std::string kv = next();
      if (!set_option(options, kv)) {
        fmt::print(stderr, "unknown option {}\n", kv);
        return 2;
      }
    } else if (a == "--features") {
      feature_angle = std::stod(next());
    } else if (a == "--seed") {
      seed = std::stoull(next());
    } else if (a == "--steps") {
      step_histogram = true;
    } else if (a == "--hausdorff") {
      hausdorff = true;
    } else if (a == "--out") {
      out = next();
    } else if (a == "--worst") {
      worst = std::stoi(next());
    } else {
      path = a;
    }
  }
  if (path.empty() || target == 0) {
    fmt::print(
        stderr,
        "usage: bench_relax_bench MESH -n N [--threads T]... [--iterations K] [--repeat R] [--set k=v]...\n");
    return 2;
  }
  if (thread_counts.empty()) thread_counts = {1, 2};
  if (step_histogram) {
    // One iteration per call: the displacement of every vertex per iteration relative to its
    // mean edge length, as a histogram every 10 iterations.
    TriangleMesh input = read_mesh(path);
    validate_mesh(input, path);
    const ReferenceMesh reference = preprocess(input, {}, path);
    ResampleOptions ro;
    ro.target_vertices = target;
    EvolvingMesh e = resample(reference, ro);
    e.permute_vertices(locality_vertex_order(e.mesh.triangles(), e.mesh.vertices_size()));
    const int total = options.iterations;
    for (int it = 0; it < total; ++it) {
      const std::vector<Vec3> before = e.positions;
      RelaxOptions o = options;
      o.iterations = 1;
      relax(e, reference, o);
      if (it % 10 != 9 && it > 3) continue;
      std::array<int, 6> bins{};
      for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
        double len = 0.0;
        int n = 0;
        e.mesh.for_each_outgoing(v, [&](Index h) {
          len += norm(e.positions[e.mesh.to_vertex(h)] - e.positions[v]);
          ++n;
        });
        const double step = n > 0 ? norm(e.positions[v] - before[v]) / (len / n) : 0.0;
        const int bin = step < 1e-5   ? 0
                        : step < 1e-4 ? 1
                        : step < 1e-3 ? 2
                        : step < 1e-2 ? 3
                        : step < 1e-1 ? 4
                                      : 5;
        ++bins[static_cast<std::size_t>(bin)];
      }
      fmt::print(
          "iteration {:3d}: step/edge <1e-5 {:5d}  <1e-4 {:5d}  <1e-3 {:5d}  <1e-2 {:5d}  <1e-1 {:5d}  more "
          "{:5d}\n",
          it + 1, bins[0], bins[1], bins[2], bins[3], bins[4], bins[5]);
    }
    return 0;
  }
  try {
    TriangleMesh input = read_mesh(path);
    validate_mesh(input, path);
    PreprocessOptions po;
    po.features.angle_deg = feature_angle;
    const ReferenceMesh reference = preprocess(input, po, path);
    ResampleOptions ro;
    ro.target_vertices = target;
    ro.seed = seed;
    EvolvingMesh start = resample(reference, ro);
    start.permute_vertices(locality_vertex_order(start.mesh.triangles(), start.mesh.vertices_size()));
    fmt::print("{}: {} -> {} vertices, {} iterations\n", path, reference.num_vertices(), target,
               options.iterations);
    std::uint64_t first_print = 0;
    for (int threads : thread_counts) {
      std::vector<double> wall, cpu;
      EvolvingMesh result;
      RelaxStats stats;
      for (int r = 0; r < repeat; ++r) {
        EvolvingMesh e = start;
        RelaxOptions o = options;
        o.threads = threads;
        const double c0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        stats = relax(e, reference, o);
        wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        cpu.push_back(cpu_seconds() - c0);
        result = std::move(e);
      }
      std::sort(wall.begin(), wall.end());
      std::sort(cpu.begin(), cpu.end());
      const TriangleMesh mesh = result.to_triangle_mesh();
      const AngleStats angles = compute_angle_stats(mesh);
      const std::uint64_t print = fingerprint(result);
      if (first_print == 0) first_print = print;
      fmt::print(
          "threads {}: relax wall {:.4f} s (min {:.4f})  cpu {:.4f} s  lloyd {:.4f} flips {:.4f}  | avg min "
          "{:.3f}  "
          "min {:.2f}  max {:.2f}  <30 {:.3f}%  val6 {:.1f}%  | moves {} skipped {} folds {} flips {} "
          "polished {} pinned {} snapped {} step {:.2e}  "
          "| {:016x}{}\n",
          threads, wall[wall.size() / 2], wall.front(), cpu[cpu.size() / 2], stats.seconds_lloyd,
          stats.seconds_flips, angles.avg_min_angle_deg, angles.min_angle_deg, angles.max_angle_deg,
          100.0 * angles.share_min_below_30, 100.0 * angles.share_valence_6, stats.moves, stats.skipped,
          stats.rejected_folds, stats.flips, stats.polished, stats.pinned, stats.snapped,
          stats.mean_step_over_edge, print, print == first_print ? "" : "  DIFFERS");
      if (worst > 0) {
        std::vector<std::pair<double, Index>> mins;
        for (Index f = 0; f < mesh.faces.size(); ++f) {
          const Triangle& t = mesh.faces[f];
          const auto a = triangle_angles(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
          mins.push_back({std::min({a[0], a[1], a[2]}) * 180.0 / std::numbers::pi, f});
        }
        std::sort(mins.begin(), mins.end());
        for (int k = 0; k < worst && k < static_cast<int>(mins.size()); ++k) {
          const Triangle& t = mesh.faces[mins[static_cast<std::size_t>(k)].second];
          fmt::print("  worst {:.2f} deg: vertices {} {} {} (flags {} {} {}) at ({:.4f}, {:.4f}, {:.4f})\n",
                     mins[static_cast<std::size_t>(k)].first, t[0], t[1], t[2], result.flags[t[0]],
                     result.flags[t[1]], result.flags[t[2]], mesh.positions[t[0]].x, mesh.positions[t[0]].y,
                     mesh.positions[t[0]].z);
          for (Index v : t) diagnose(result, reference, v);
        }
      }
      if (hausdorff && threads == thread_counts.front()) {
        const DistanceStats d = surface_distance(mesh, input);
        fmt::print("  hausdorff {:.3e} of the bbox diagonal (metro {:.3e}), forward {:.3e} backward {:.3e}\n",
                   d.relative_hausdorff, d.metro_relative_hausdorff, d.forward_max / d.diagonal,
                   d.backward_max / d.diagonal);
        // Where the input is farthest from the result (the backward Hausdorff side, at vertices).
        const TriangleBvh bvh(mesh);
        std::vector<std::pair<double, Index>> far;
        for (Index v = 0; v < input.positions.size(); ++v)
          far.push_back({bvh.closest(input.positions[v]).distance, v});
        std::partial_sort(far.begin(), far.begin() + std::min<std::size_t>(3, far.size()), far.end(),
                          [](const auto& a, const auto& b) { return a.first > b.first; });
        for (std::size_t k = 0; k < 3 && k < far.size(); ++k) {
          const Vec3& p = input.positions[far[k].second];
          fmt::print(
              "  input vertex {} at ({:.4f}, {:.4f}, {:.4f}) is {:.3e} of the diagonal from the result\n",
              far[k].second, p.x, p.y, p.z, far[k].first / d.diagonal);
        }
      }
      if (!out.empty() && threads == thread_counts.front()) write_mesh(out, mesh);
    }
  } catch (const std::exception& ex) {
    fmt::print(stderr, "error: {}\n", ex.what());
    return 1;
  }
  return 0;
}
