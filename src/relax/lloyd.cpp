// Lloyd relaxation towards a weighted CVT on the reference surface (paper §5 after [SAG03];
// ALGORITHM.md §9), relocating each vertex onto R (§10) with Jacobi double buffering so that
// the vertices run in parallel (§13) and the result does not depend on the thread count.
#include "relax/lloyd.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "isoremesh/errors.h"
#include "mesh/delaunay_flips.h"
#include "relax/ring_flattening.h"
#include "relax/voronoi_cell.h"

namespace isoremesh {

namespace {

using relaxation::CellStatus;
using relaxation::CellWorkspace;
using relaxation::FlatRing;

// Consecutive vertices (spatially coherent in first-appearance order) per parallel task.
constexpr std::size_t kChunk = 512;
// Centroids closer than this fraction of the mean spoke length are not worth a relocation.
constexpr double kStationary = 1e-6;
// A triangle "agrees" with R when its normal has a clearly positive component along the
// reference normals: dot(N, n_ref) > kAgree · (longest edge)² · |n_ref|.
constexpr double kAgree = 1e-10;

enum class Outcome : std::uint8_t { fixed, moved, skipped, stationary };

bool agrees_with_reference(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& reference_normal) {
  const Vec3 n = cross(b - a, c - a);
  const double l2 = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
  const double rn = norm(reference_normal);
  if (!(l2 > 0.0) || !(rn > 0.0)) return false;
  return dot(n, reference_normal) > kAgree * l2 * rn;
}

struct Workspace {
  std::vector<Index> ring;
  std::vector<Vec3> ring_positions;
  std::vector<double> rho_ring;
  std::vector<std::uint8_t> clip;
  FlatRing flat;
  CellWorkspace cell;
};

// Everything one Lloyd pass reads (iteration k) and writes (iteration k+1, own slot only).
struct Pass {
  const EvolvingMesh& e;
  const ReferenceMesh& r;
  const relaxation::Relocator& relocator;
  const std::vector<std::uint8_t>& free;
  const std::vector<double>& rho;
  std::vector<SurfacePoint>& next_refs;
  std::vector<Vec3>& next_positions;
  std::vector<Outcome>& outcome;
  std::vector<std::uint8_t>& hit_barrier;
  std::vector<double>& step_ratio;

  [[nodiscard]] Vec3 reference_normal(const SurfacePoint& a, const SurfacePoint& b, const SurfacePoint& c) const {
    return r.face_normals[a.face] + r.face_normals[b.face] + r.face_normals[c.face];
  }

  void run_vertex(Index v, Workspace& w) const {
    next_refs[v] = e.refs[v];
    next_positions[v] = e.positions[v];
    hit_barrier[v] = 0;
    step_ratio[v] = 0.0;
    if (!free[v]) {
      outcome[v] = Outcome::fixed;
      return;
    }
    outcome[v] = Outcome::skipped;
    const HalfedgeMesh& m = e.mesh;
    w.ring.clear();
    w.ring_positions.clear();
    w.rho_ring.clear();
    w.clip.clear();
    m.for_each_outgoing(v, [&](Index h) {
      const Index u = m.to_vertex(h);
      w.ring.push_back(u);
      w.ring_positions.push_back(e.positions[u]);
      w.rho_ring.push_back(rho[u]);
      // The link edge w_i -> w_{i+1} of the fan triangle (v, w_i, w_{i+1}).
      const Index link = m.next(h);
      w.clip.push_back(m.is_feature_edge(link) || m.is_boundary_edge(link) ? 1 : 0);
    });
    const Vec3 x = e.positions[v];
    if (!relaxation::flatten_ring(x, w.ring_positions, w.flat)) return;
    const auto cell = relaxation::weighted_cell_centroid(w.flat, rho[v], w.rho_ring, w.clip, w.cell);
    if (cell.status != CellStatus::ok) return;
    double mean_radius = 0.0;
    for (double rr : w.flat.radius) mean_radius += rr;
    mean_radius /= static_cast<double>(w.flat.radius.size());
    if (relaxation::norm(cell.centroid) < kStationary * mean_radius) {
      outcome[v] = Outcome::stationary;
      return;
    }
    const auto loc = relaxation::locate_in_fan(w.flat, cell.centroid);
    const int n = w.flat.size();
    const Index wj = w.ring[static_cast<std::size_t>(loc.sector)];
    const Index wk = w.ring[static_cast<std::size_t>((loc.sector + 1) % n)];
    relaxation::RelocationRequest request;
    request.refs = {e.refs[v], e.refs[wj], e.refs[wk]};
    request.positions = {x, e.positions[wj], e.positions[wk]};
    request.beta = loc.beta;
    request.planar_length = relaxation::norm(loc.target);
    const relaxation::Relocation moved = relocator.relocate(request);
    hit_barrier[v] = moved.hit_barrier ? 1 : 0;
    if (moved.status != relaxation::RelocationStatus::moved) return;
    const Vec3 y = r.point(moved.point);
    if (!is_finite(y)) return;
    // No fold against the neighbours' current positions (the global pass below also checks
    // the neighbours' new positions).
    for (std::size_t i = 0; i < w.ring.size(); ++i) {
      const Index a = w.ring[i];
      const Index b = w.ring[(i + 1) % w.ring.size()];
      const bool before = agrees_with_reference(x, e.positions[a], e.positions[b],
                                                reference_normal(e.refs[v], e.refs[a], e.refs[b]));
      if (!before) continue;
      if (!agrees_with_reference(y, e.positions[a], e.positions[b],
                                 reference_normal(moved.point, e.refs[a], e.refs[b])))
        return;
    }
    next_refs[v] = moved.point;
    next_positions[v] = y;
    outcome[v] = Outcome::moved;
    step_ratio[v] = request.planar_length / mean_radius;
  }
};

void validate(const EvolvingMesh& e, const ReferenceMesh& r, const RelaxOptions& o) {
  if (o.iterations < 0) throw InvalidOptions(fmt::format("relax: iterations must be >= 0 (got {})", o.iterations));
  if (o.threads < 0) throw InvalidOptions(fmt::format("relax: threads must be >= 0 (got {})", o.threads));
  if (!std::isfinite(o.density_exponent))
    throw InvalidOptions("relax: density exponent must be finite");
  const Index nv = e.mesh.vertices_size();
  if (e.refs.size() != nv || e.positions.size() != nv || e.flags.size() != nv)
    throw InvalidInput(fmt::format("relax: evolving mesh has {} vertices but {} surface points, {} positions, {} flags",
                                   nv, e.refs.size(), e.positions.size(), e.flags.size()));
  for (Index v = 0; v < nv; ++v) {
    if (e.mesh.is_deleted_vertex(v) || e.mesh.is_isolated(v)) continue;
    if (e.refs[v].face >= r.num_faces())
      throw InvalidInput(fmt::format("relax: vertex {} has its surface point on face {}, but the reference mesh has {} faces",
                                     v, e.refs[v].face, r.num_faces()));
  }
  if (r.density.size() != r.num_vertices() || r.face_normals.size() != r.num_faces())
    throw InvalidInput("relax: reference mesh lacks densities or face normals");
}

std::vector<std::uint8_t> free_vertices(const EvolvingMesh& e) {
  const HalfedgeMesh& m = e.mesh;
  std::vector<std::uint8_t> free(m.vertices_size(), 0);
  for (Index v = 0; v < m.vertices_size(); ++v) {
    if (m.is_deleted_vertex(v) || m.is_isolated(v) || m.is_boundary_vertex(v)) continue;
    if (e.has(v, kVertexFeature) || e.has(v, kVertexCorner)) continue;
    // [A] freezes every vertex with an incident feature edge, flagged or not.
    if (m.feature_valence(v) > 0) continue;
    free[v] = 1;
  }
  return free;
}

template <class Body>
void parallel_chunks(tbb::task_arena& arena, std::size_t n, const Body& body) {
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t c = range.begin(); c != range.end(); ++c) body(c * kChunk, std::min(n, (c + 1) * kChunk));
        },
        tbb::simple_partitioner());
  });
}

// Undoes moves, in a fixed serial order, until no triangle that agreed with R before the pass
// disagrees after it (now with all neighbours at their new positions). Returns the number undone.
std::size_t undo_folding_moves(const EvolvingMesh& e, const ReferenceMesh& r, std::vector<SurfacePoint>& next_refs,
                               std::vector<Vec3>& next_positions, std::vector<Outcome>& outcome) {
  const HalfedgeMesh& m = e.mesh;
  auto normal = [&](const SurfacePoint& a, const SurfacePoint& b, const SurfacePoint& c) {
    return r.face_normals[a.face] + r.face_normals[b.face] + r.face_normals[c.face];
  };
  std::vector<std::uint8_t> agreed(m.faces_size(), 0);
  for (Index f = 0; f < m.faces_size(); ++f) {
    if (m.is_deleted_face(f)) continue;
    const auto t = m.face_vertices(f);
    agreed[f] = agrees_with_reference(e.positions[t[0]], e.positions[t[1]], e.positions[t[2]],
                                      normal(e.refs[t[0]], e.refs[t[1]], e.refs[t[2]]))
                    ? 1
                    : 0;
  }
  std::size_t undone = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (Index f = 0; f < m.faces_size(); ++f) {
      if (!agreed[f]) continue;
      const auto t = m.face_vertices(f);
      if (outcome[t[0]] != Outcome::moved && outcome[t[1]] != Outcome::moved && outcome[t[2]] != Outcome::moved)
        continue;
      if (agrees_with_reference(next_positions[t[0]], next_positions[t[1]], next_positions[t[2]],
                                normal(next_refs[t[0]], next_refs[t[1]], next_refs[t[2]])))
        continue;
      for (Index v : t) {
        if (outcome[v] != Outcome::moved) continue;
        next_refs[v] = e.refs[v];
        next_positions[v] = e.positions[v];
        outcome[v] = Outcome::skipped;
        ++undone;
      }
      changed = true;
    }
  }
  return undone;
}

}  // namespace

RelaxStats relax(EvolvingMesh& mesh, const ReferenceMesh& reference, const RelaxOptions& options) {
  using Clock = std::chrono::steady_clock;
  validate(mesh, reference, options);
  RelaxStats stats;
  const auto relocator = relaxation::make_relocator(options.relocation, reference);
  // More threads than cores cannot help, and TBB would warn (print) when asked for them.
  const int cores = tbb::info::default_concurrency();
  const int threads = options.threads > 0 ? std::min(options.threads, cores) : cores;
  tbb::task_arena arena(threads);

  const Index nv = mesh.mesh.vertices_size();
  mesh.update_positions(reference);  // establish I0 even if the caller moved positions
  const std::vector<std::uint8_t> free = free_vertices(mesh);
  std::vector<double> rho(nv, 0.0);
  std::vector<SurfacePoint> next_refs(nv);
  std::vector<Vec3> next_positions(nv);
  std::vector<Outcome> outcome(nv, Outcome::fixed);
  std::vector<std::uint8_t> hit_barrier(nv, 0);
  std::vector<double> step_ratio(nv, 0.0);

  auto flip = [&] {
    const auto t0 = Clock::now();
    stats.flips += restore_delaunay(mesh.mesh, mesh.positions);
    stats.seconds_flips += std::chrono::duration<double>(Clock::now() - t0).count();
  };

  for (int it = 0; it < options.iterations; ++it) {
    if (options.flip_between_iterations) flip();
    const auto t0 = Clock::now();
    parallel_chunks(arena, nv, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        const SurfacePoint& p = mesh.refs[v];
        rho[v] = p.face < reference.num_faces() ? std::pow(reference.density_at(p), options.density_exponent) : 0.0;
      }
    });
    const Pass pass{mesh, reference, *relocator, free, rho, next_refs, next_positions, outcome, hit_barrier, step_ratio};
    parallel_chunks(arena, nv, [&](std::size_t begin, std::size_t end) {
      Workspace work;
      for (std::size_t v = begin; v < end; ++v) pass.run_vertex(static_cast<Index>(v), work);
    });
    const std::size_t undone = undo_folding_moves(mesh, reference, next_refs, next_positions, outcome);
    // Serial, in vertex order: the statistics are the same for any thread count.
    std::size_t moved = 0;
    double step_sum = 0.0;
    for (Index v = 0; v < nv; ++v) {
      if (outcome[v] == Outcome::moved) {
        ++moved;
        step_sum += step_ratio[v];
      } else if (outcome[v] == Outcome::skipped) {
        ++stats.skipped;
      }
      if (hit_barrier[v]) ++stats.blocked_by_barrier;
    }
    stats.moves += moved;
    stats.rejected_folds += undone;
    stats.mean_step_over_edge = moved > 0 ? step_sum / static_cast<double>(moved) : 0.0;
    mesh.refs.swap(next_refs);
    mesh.positions.swap(next_positions);
    stats.seconds_lloyd += std::chrono::duration<double>(Clock::now() - t0).count();
    stats.iterations_done = it + 1;
    if (options.progress && !options.progress(it + 1, options.iterations)) return stats;
  }
  if (options.flip_between_iterations && options.iterations > 0) flip();
  return stats;
}

}  // namespace isoremesh
