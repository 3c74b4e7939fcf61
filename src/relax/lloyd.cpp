// Lloyd relaxation towards a weighted CVT on the reference surface (paper §5 after [SAG03];
// ALGORITHM.md §9), relocating each vertex onto R (§10). Parallel (§13) either as Jacobi double
// buffering or as Gauss–Seidel over colour classes of a vertex colouring; both give results that
// do not depend on the thread count, because no task reads what another task of the same pass
// writes and every sum is taken over fixed chunks in a fixed order.
#include "relax/lloyd.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>

#include "isoremesh/errors.h"
#include "relax/delaunay_pass.h"
#include "relax/error_pins.h"
#include "relax/fast_trig.h"
#include "relax/gap_repair.h"
#include "relax/ring_flattening.h"
#include "relax/triangle_guards.h"
#include "relax/voronoi_cell.h"
#include "relax/worker_pool.h"

namespace isoremesh {

namespace {

using relaxation::agrees_with_reference;
using relaxation::CellStatus;
using relaxation::CellWorkspace;
using relaxation::FlatRing;
using relaxation::kAgree;
using relaxation::min_angle_sin2;
using relaxation::WorkerPool;

// Vertices per task. Fixed (not derived from the thread count): the per-chunk partial sums are
// added in chunk order, so the statistics are the same for any number of threads.
constexpr std::size_t kChunk = 32;
// Centroids closer than this fraction of the mean spoke length are not worth a relocation.
constexpr double kStationary = 1e-6;
constexpr std::uint16_t kNoColor = 0xFFFF;
// Repair passes after the last iteration (each followed by Delaunay flips).
constexpr int kPolishPasses = 4;
constexpr int kPolishDirections = 8;

// Error snap passes after the last iteration (each followed by Delaunay flips). One: a second
// pass changed nothing on the horse and Igea (seeds 1–5) and costs a BVH of the mesh.
constexpr int kSnapPasses = 1;
constexpr int kSnapPolishPasses = 4;

// Whether error pins are placed before iteration `it` of `total`: at 10, 30, 50 and 70% of the
// run. Early, because relaxation drifts vertices off thin tips steadily (the horse's ear tip
// goes from 0.8 to 1.5 edge lengths away from the nearest vertex over 100 iterations), and
// repeated, because a long thin part (the camel's ear) empties further after the first pins;
// the last at 70%, so that the neighbours of a pinned vertex have time to relax around it.
bool pin_pass(int it, int total) {
  if (total < 10) return false;
  for (const int percent : {10, 30, 50, 70})
    if (it == percent * total / 100) return true;
  return false;
}

enum class Outcome : std::uint8_t { fixed, moved, skipped, stationary, folded };

// A Lloyd move, made and not yet stored (see batch_moves in relax()).
struct Move {
  Index v;
  SurfacePoint ref;
  Vec3 position;
};

// Per thread, and written all the time (every push_back moves a vector's end): on cache lines of
// its own, so that the threads' workspaces do not share one (false sharing).
// The ring arrays only grow (to the largest valence seen); the first n entries are the ring of
// the last gather().
struct alignas(64) Workspace {
  std::size_t n = 0;
  std::vector<Move> moves;  // of the current chunk, when batched
  std::vector<Index> ring;
  std::vector<Vec3> ring_positions;
  std::vector<Vec3> ring_normals;  // normal of the reference face under each neighbour
  std::vector<double> rho_ring;
  std::vector<std::uint8_t> clip;
  FlatRing flat;
  CellWorkspace cell;

  void grow() {
    const std::size_t size = 2 * ring.size() + 16;
    ring.resize(size);
    ring_positions.resize(size);
    ring_normals.resize(size);
    rho_ring.resize(size);
    clip.resize(size);
  }
  [[nodiscard]] std::span<const Vec3> positions() const { return {ring_positions.data(), n}; }
  [[nodiscard]] std::span<const double> rho() const { return {rho_ring.data(), n}; }
  [[nodiscard]] std::span<const std::uint8_t> clipped() const { return {clip.data(), n}; }
};

struct Proposal {
  SurfacePoint ref;
  Vec3 position;
  double step = 0.0;  // |v*| / mean spoke length
  bool barrier = false;
};

// Per-chunk counters of one pass, summed in chunk order.
struct ChunkStats {
  std::size_t moved = 0;
  std::size_t skipped = 0;
  std::size_t folded = 0;
  std::size_t barrier = 0;
  double step_sum = 0.0;

  void count(Outcome o, const Proposal& p) {
    if (p.barrier) ++barrier;
    switch (o) {
      case Outcome::moved:
        ++moved;
        step_sum += p.step;
        break;
      case Outcome::folded:
        ++folded;
        ++skipped;
        break;
      case Outcome::skipped:
        ++skipped;
        break;
      case Outcome::fixed:
      case Outcome::stationary:
        break;
    }
  }
};

// One vertex's Lloyd step: flattened ring, (constrained, weighted) Voronoi cell, centroid,
// relocation on R and the fold guard against the neighbours' current positions.
struct Kernel {
  const HalfedgeMesh& m;
  const ReferenceMesh& r;
  const relaxation::Relocator& relocator;
  const std::vector<double>* rho;  // per vertex; null for constant density
  double omega;
  bool fallback;
  double sliver_sin2;  // sin² of the sliver guard angle; 0 = off
  //! Per vertex of E: the normal of R's face under it (face_normals[refs[v].face]), kept in step
  //! with the surface points by relax(); null = look it up in R. Read per ring neighbour, it
  //! saves a cache miss into R's face array for each (most of gather()'s time on large meshes).
  const Vec3* vertex_face_normals = nullptr;
  // Error pins: a tethered vertex may not move farther than sqrt(tether_r2[v]) from tether[v]
  // (tether_r2[v] < 0: not tethered). Null when error pins are off.
  const Vec3* tether = nullptr;
  const double* tether_r2 = nullptr;
  double odt_guard_sin2 = 0.0;  // sin² of RelaxOptions::odt_guard_deg; 0 = off

  [[nodiscard]] bool leaves_tether(Index v, const Vec3& y) const {
    return tether != nullptr && tether_r2[v] >= 0.0 && squared_norm(y - tether[v]) > tether_r2[v];
  }

  [[nodiscard]] Vec3 reference_normal(const SurfacePoint& a, const SurfacePoint& b,
                                      const SurfacePoint& c) const {
    return r.face_normals[a.face] + r.face_normals[b.face] + r.face_normals[c.face];
  }

  // The ring of v (counter-clockwise), its positions, reference normals, densities and which
  // link edges are constrained; returns whether any is.
  bool gather(Index v, const SurfacePoint* refs, const Vec3* positions, Workspace& w) const {
    bool any_clip = false;
    const Index start = m.halfedge(v);
    Index h = start;
    std::size_t n = 0;
    do {
      if (n == w.ring.size()) w.grow();
      const Index u = m.to_vertex(h);
      w.ring[n] = u;
      w.ring_positions[n] = positions[u];
      w.ring_normals[n] = vertex_face_normals ? vertex_face_normals[u] : r.face_normals[refs[u].face];
      if (rho) w.rho_ring[n] = (*rho)[u];
      // The link edge w_i -> w_{i+1} of the fan triangle (v, w_i, w_{i+1}).
      const Index link = m.next(h);
      const bool clip = m.is_feature_edge(link) || m.is_boundary_edge(link);
      w.clip[n] = clip ? 1 : 0;
      any_clip = any_clip || clip;
      ++n;
      h = m.ccw_rotated(h);
    } while (h != start);
    w.n = n;
    return any_clip;
  }

  // The smallest angle of v's fan (as sin², which grows with the angle up to 60°) with v at y.
  [[nodiscard]] static double fan_min_sin2(const Vec3& y, const Workspace& w) {
    double worst = std::numeric_limits<double>::infinity();
    const std::size_t n = w.n;
    for (std::size_t i = 0; i < n; ++i)
      worst =
          std::min(worst, min_angle_sin2(y, w.ring_positions[i], w.ring_positions[i + 1 < n ? i + 1 : 0]));
    return worst;
  }

  // Repair of a vertex next to a thin triangle: tries the Lloyd centroid, the centroid of the
  // flattened ring and the halfway points towards both, relocated on R, and keeps the one that
  // widens the smallest angle of the fan most (with the fold guard). False if none widens it.
  bool polish(Index v, const SurfacePoint* refs, const Vec3* positions, Workspace& w, Proposal& out) const {
    const bool any_clip = gather(v, refs, positions, w);
    const Vec3 x = positions[v];
    if (!relaxation::flatten_ring(x, w.positions(), w.flat)) return false;
    std::array<relaxation::Vec2, 4 + 2 * kPolishDirections> targets;
    std::size_t count = 0;
    const auto cell = relaxation::weighted_cell_centroid(
        w.flat, rho ? (*rho)[v] : 1.0, rho ? w.rho() : std::span<const double>(),
        any_clip ? w.clipped() : std::span<const std::uint8_t>(), w.cell);
    if (cell.status == CellStatus::ok) {
      targets[count++] = cell.centroid;
      targets[count++] = 0.5 * cell.centroid;
    }
    const auto ring_centroid = relaxation::fan_centroid(w.flat.q);
    if (ring_centroid.status == CellStatus::ok) {
      targets[count++] = ring_centroid.centroid;
      targets[count++] = 0.5 * ring_centroid.centroid;
    }
    // A small search around v: kPolishDirections directions at a quarter and at half the
    // shortest spoke.
    double shortest = std::numeric_limits<double>::infinity();
    for (double rr : w.flat.radius) shortest = std::min(shortest, rr);
    for (int k = 0; k < kPolishDirections; ++k) {
      double sn = 0.0, cs = 0.0;
      relaxation::sin_cos(2.0 * std::numbers::pi * k / kPolishDirections, sn, cs);
      targets[count++] = {0.25 * shortest * cs, 0.25 * shortest * sn};
      targets[count++] = {0.5 * shortest * cs, 0.5 * shortest * sn};
    }
    double best = fan_min_sin2(x, w);
    bool found = false;
    const std::size_t n = w.n;
    for (std::size_t k = 0; k < count; ++k) {
      const auto loc = relaxation::locate_in_fan(w.flat, targets[k]);
      const Index wj = w.ring[static_cast<std::size_t>(loc.sector)];
      const Index wk =
          w.ring[static_cast<std::size_t>(loc.sector) + 1 < n ? static_cast<std::size_t>(loc.sector) + 1 : 0];
      relaxation::RelocationRequest request;
      request.refs = {refs[v], refs[wj], refs[wk]};
      request.positions = {x, positions[wj], positions[wk]};
      request.beta = loc.beta;
      request.planar_length = relaxation::norm(loc.target);
      if (!(request.planar_length > 0.0)) continue;
      const relaxation::Relocation moved = relocator.relocate(request);
      if (moved.status != relaxation::RelocationStatus::moved) continue;
      const Vec3 y = r.point(moved.point);
      if (!is_finite(y) || leaves_tether(v, y)) continue;
      const double quality = fan_min_sin2(y, w);
      if (!(quality > best)) continue;
      bool folds = false;
      for (std::size_t i = 0; i < n && !folds; ++i) {
        const Index a = w.ring[i];
        const Index b = w.ring[i + 1 < n ? i + 1 : 0];
        folds =
            !agrees_with_reference(y, positions[a], positions[b],
                                   reference_normal(moved.point, refs[a], refs[b])) &&
            agrees_with_reference(x, positions[a], positions[b], reference_normal(refs[v], refs[a], refs[b]));
      }
      if (folds) continue;
      best = quality;
      out.ref = moved.point;
      out.position = y;
      found = true;
    }
    return found;
  }

  Outcome propose(Index v, const SurfacePoint* refs, const Vec3* positions, Workspace& w,
                  Proposal& out) const {
    const bool any_clip = gather(v, refs, positions, w);
    if (!relaxation::flatten_ring(positions[v], w.positions(), w.flat)) return Outcome::skipped;
    return propose_flattened(v, refs, positions, w, any_clip, out);
  }

  // The Lloyd step of v, whose ring is gathered and flattened in w.
  Outcome propose_flattened(Index v, const SurfacePoint* refs, const Vec3* positions, Workspace& w,
                            bool any_clip, Proposal& out) const {
    const auto cell = relaxation::weighted_cell_centroid(
        w.flat, rho ? (*rho)[v] : 1.0, rho ? w.rho() : std::span<const double>(),
        any_clip ? w.clipped() : std::span<const std::uint8_t>(), w.cell);
    relaxation::Vec2 centroid = cell.centroid;
    if (cell.status != CellStatus::ok) {
      // No usable Voronoi cell (the ring is far from Delaunay, e.g. where R bends sharply at the
      // scale of the ring): move towards the centroid of the flattened ring polygon instead, so
      // that the vertex is not stuck in a bad configuration.
      if (!fallback) return Outcome::skipped;
      const auto ring_centroid = relaxation::fan_centroid(w.flat.q);
      if (ring_centroid.status != CellStatus::ok) return Outcome::skipped;
      centroid = ring_centroid.centroid;
    }
    return move_towards(v, refs, positions, w, omega * centroid, out);
  }

  // The step of the iteration: ODT or Lloyd.
  Outcome step(bool odt, Index v, const SurfacePoint* refs, const Vec3* positions, Workspace& w,
               Proposal& out) const {
    return odt ? propose_odt(v, refs, positions, w, out) : propose(v, refs, positions, w, out);
  }

  // The ODT step (RelaxOptions::odt_iterations): v moves to the ODT position of its fan, unless
  // that leaves the fan's smallest angle below both odt_guard_sin2 and its present value. Where
  // the fan has no ODT position, the Lloyd step instead.
  Outcome propose_odt(Index v, const SurfacePoint* refs, const Vec3* positions, Workspace& w,
                      Proposal& out) const {
    const bool any_clip = gather(v, refs, positions, w);
    const Vec3 x = positions[v];
    if (!relaxation::flatten_ring(x, w.positions(), w.flat)) return Outcome::skipped;
    const auto odt =
        relaxation::odt_centre(w.flat, rho ? (*rho)[v] : 1.0, rho ? w.rho() : std::span<const double>());
    if (odt.status != CellStatus::ok) return propose_flattened(v, refs, positions, w, any_clip, out);
    const Outcome o = move_towards(v, refs, positions, w, odt.centroid, out);
    if (o == Outcome::moved && odt_guard_sin2 > 0.0) {
      const double after = fan_min_sin2(out.position, w);
      if (after < odt_guard_sin2 && after < fan_min_sin2(x, w)) return Outcome::folded;
    }
    return o;
  }

  // Moves v towards `target` in its flattened ring (gathered in w): relocation on R, tether, fold
  // and sliver guards.
  Outcome move_towards(Index v, const SurfacePoint* refs, const Vec3* positions, Workspace& w,
                       relaxation::Vec2 target, Proposal& out) const {
    const Vec3 x = positions[v];
    double mean_radius = 0.0;
    for (double rr : w.flat.radius) mean_radius += rr;
    mean_radius /= static_cast<double>(w.flat.radius.size());
    if (relaxation::norm(target) < kStationary * mean_radius) return Outcome::stationary;
    const auto loc = relaxation::locate_in_fan(w.flat, target);
    const int n = w.flat.size();
    const Index wj = w.ring[static_cast<std::size_t>(loc.sector)];
    const Index wk = w.ring[static_cast<std::size_t>(loc.sector + 1 < n ? loc.sector + 1 : 0)];
    relaxation::RelocationRequest request;
    request.refs = {refs[v], refs[wj], refs[wk]};
    request.positions = {x, positions[wj], positions[wk]};
    request.beta = loc.beta;
    request.planar_length = relaxation::norm(loc.target);
    const relaxation::Relocation moved = relocator.relocate(request);
    out.barrier = moved.hit_barrier;
    if (moved.status != relaxation::RelocationStatus::moved) return Outcome::skipped;
    const Vec3 y = r.point(moved.point);
    if (!is_finite(y) || leaves_tether(v, y)) return Outcome::skipped;
    // No triangle of the fan that agreed with R may stop agreeing. As agrees_with_reference()
    // on (y, w_i, w_{i+1}), with the spokes from y shared between neighbouring triangles.
    const std::size_t ring_size = w.n;
    const Vec3 n_y = r.face_normals[moved.point.face];
    const Vec3 e_first = w.ring_positions[0] - y;
    const double l_first = squared_norm(e_first);
    Vec3 ea = e_first;
    double la = l_first;
    for (std::size_t i = 0; i < ring_size; ++i) {
      const bool last = i + 1 == ring_size;
      const Vec3 eb = last ? e_first : w.ring_positions[i + 1] - y;
      const double lb = last ? l_first : squared_norm(eb);
      const Vec3& nb = w.ring_normals[last ? 0 : i + 1];
      const Vec3 reference = n_y + w.ring_normals[i] + nb;
      const Vec3 normal = cross(ea, eb);
      const double d = dot(normal, reference);
      const double ll = squared_norm(eb - ea);
      const double l2 = std::max({la, ll, lb});
      const double rn2 = squared_norm(reference);
      const bool agrees = d > 0.0 && l2 > 0.0 && rn2 > 0.0 && d * d > (kAgree * kAgree) * (l2 * l2) * rn2;
      if (!agrees) {
        const Index a = w.ring[i];
        const Index b = w.ring[last ? 0 : i + 1];
        if (agrees_with_reference(x, positions[a], positions[b], reference_normal(refs[v], refs[a], refs[b])))
          return Outcome::folded;
      } else if (sliver_sin2 > 0.0 &&
                 squared_norm(normal) < sliver_sin2 * l2 * (la + lb + ll - l2 - std::min({la, lb, ll}))) {
        // The move would make a sliver (smallest angle below the guard angle: sin² of the
        // smallest angle is |n|² over the product of the two longer squared sides). Refuse it
        // unless the triangle was at least as thin before.
        const Index a = w.ring[i];
        const Index b = w.ring[last ? 0 : i + 1];
        if (min_angle_sin2(x, positions[a], positions[b]) > min_angle_sin2(y, positions[a], positions[b]))
          return Outcome::folded;
      }
      ea = eb;
      la = lb;
    }
    out.ref = moved.point;
    out.position = y;
    out.step = request.planar_length / mean_radius;
    return Outcome::moved;
  }
};

void validate(const EvolvingMesh& e, const ReferenceMesh& r, const RelaxOptions& o) {
  if (o.iterations < 0)
    throw InvalidOptions(fmt::format("relax: iterations must be >= 0 (got {})", o.iterations));
  if (o.threads < 0) throw InvalidOptions(fmt::format("relax: threads must be >= 0 (got {})", o.threads));
  if (!std::isfinite(o.density_exponent)) throw InvalidOptions("relax: density exponent must be finite");
  if (!(o.polish_below_deg >= 0.0 && o.polish_below_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: polish angle must lie in [0, 60) degrees (got {})", o.polish_below_deg));
  if (!(o.sliver_guard_deg >= 0.0 && o.sliver_guard_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: sliver guard must lie in [0, 60) degrees (got {})", o.sliver_guard_deg));
  if (!(o.over_relaxation > 0.0 && o.over_relaxation < 2.0))
    throw InvalidOptions(
        fmt::format("relax: over-relaxation must lie in (0, 2) (got {})", o.over_relaxation));
  if (o.odt_iterations < 0)
    throw InvalidOptions(fmt::format("relax: ODT iterations must be >= 0 (got {})", o.odt_iterations));
  if (!(o.odt_guard_deg >= 0.0 && o.odt_guard_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: the ODT guard angle must lie in [0, 60) (got {})", o.odt_guard_deg));
  if (!(o.snap_far_ratio >= 0.0 && std::isfinite(o.snap_far_ratio)))
    throw InvalidOptions(fmt::format("relax: snap ratio must be finite and >= 0 (got {})", o.snap_far_ratio));
  if (!(o.snap_min_angle_deg >= 0.0 && o.snap_min_angle_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: snap angle must lie in [0, 60) degrees (got {})", o.snap_min_angle_deg));
  if (!(o.snap_move_angle_deg >= 0.0 && o.snap_move_angle_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: snap move angle must lie in [0, 60) degrees (got {})", o.snap_move_angle_deg));
  if (!(o.snap_polish_deg >= 0.0 && o.snap_polish_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: snap polish angle must lie in [0, 60) degrees (got {})", o.snap_polish_deg));
  if (!(o.snap_max_share >= 0.0 && o.snap_max_share <= 1.0))
    throw InvalidOptions(fmt::format("relax: snap share must lie in [0, 1] (got {})", o.snap_max_share));
  if (!(o.snap_gain > 0.0 && o.snap_gain <= 1.0))
    throw InvalidOptions(fmt::format("relax: snap gain must lie in (0, 1] (got {})", o.snap_gain));
  if (!(o.gap_far_ratio >= 0.0 && std::isfinite(o.gap_far_ratio)))
    throw InvalidOptions(fmt::format("relax: gap ratio must be finite and >= 0 (got {})", o.gap_far_ratio));
  if (!(o.gap_min_angle_deg >= 0.0 && o.gap_min_angle_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: gap angle must lie in [0, 60) degrees (got {})", o.gap_min_angle_deg));
  if (!(o.gap_max_share >= 0.0 && o.gap_max_share <= 1.0))
    throw InvalidOptions(fmt::format("relax: gap share must lie in [0, 1] (got {})", o.gap_max_share));
  if (!(o.gap_gain > 0.0 && o.gap_gain <= 1.0))
    throw InvalidOptions(fmt::format("relax: gap gain must lie in (0, 1] (got {})", o.gap_gain));
  if (!(o.gap_nudge_deg >= 0.0 && o.gap_nudge_deg < 60.0))
    throw InvalidOptions(
        fmt::format("relax: gap nudge must lie in [0, 60) degrees (got {})", o.gap_nudge_deg));
  const Index nv = e.mesh.vertices_size();
  if (e.refs.size() != nv || e.positions.size() != nv || e.flags.size() != nv)
    throw InvalidInput(
        fmt::format("relax: evolving mesh has {} vertices but {} surface points, {} positions, {} flags", nv,
                    e.refs.size(), e.positions.size(), e.flags.size()));
  for (Index v = 0; v < nv; ++v) {
    if (e.mesh.is_deleted_vertex(v) || e.mesh.is_isolated(v)) continue;
    if (e.refs[v].face >= r.num_faces())
      throw InvalidInput(fmt::format(
          "relax: vertex {} has its surface point on face {}, but the reference mesh has {} faces", v,
          e.refs[v].face, r.num_faces()));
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

// Two halves of E for the threads: the vertices below and above the median coordinate along the
// axis whose median plane cuts the fewest edges. The colour classes list each half's vertices
// together, so that with two threads (the first claims chunks from the front, the other from the
// back) each thread moves the vertices of its own half and reads the other's only along the cut:
// a ring read of a position the other core has just written, and the other core's next store to
// that line, each wait for the line to move between the cores. Splitting by vertex number instead
// cuts 4-5 times as many edges (Igea). Within a class the order does not change the result.
std::vector<std::uint8_t> halves(const EvolvingMesh& e, const std::vector<std::uint8_t>& free) {
  const HalfedgeMesh& m = e.mesh;
  const Index nv = m.vertices_size();
  std::vector<double> coordinate;
  coordinate.reserve(nv);
  std::array<double, 3> median{};
  for (int axis = 0; axis < 3; ++axis) {
    coordinate.clear();
    for (Index v = 0; v < nv; ++v)
      if (free[v]) coordinate.push_back(e.positions[v][axis]);
    if (coordinate.empty()) return {};
    const auto mid = coordinate.begin() + static_cast<std::ptrdiff_t>(coordinate.size() / 2);
    std::nth_element(coordinate.begin(), mid, coordinate.end());
    median[static_cast<std::size_t>(axis)] = *mid;
  }
  std::array<std::size_t, 3> cuts{};
  for (Index h = 0; h < m.halfedges_size(); h += 2) {
    if (m.is_deleted_halfedge(h)) continue;
    const Vec3& a = e.positions[m.from_vertex(h)];
    const Vec3& b = e.positions[m.to_vertex(h)];
    for (int axis = 0; axis < 3; ++axis) {
      const double cut = median[static_cast<std::size_t>(axis)];
      if ((a[axis] < cut) != (b[axis] < cut)) ++cuts[static_cast<std::size_t>(axis)];
    }
  }
  const auto best = std::min_element(cuts.begin(), cuts.end()) - cuts.begin();
  const int axis = static_cast<int>(best);
  const double cut = median[static_cast<std::size_t>(best)];
  std::vector<std::uint8_t> side(nv, 0);
  for (Index v = 0; v < nv; ++v) side[v] = e.positions[v][axis] < cut ? 0 : 1;
  return side;
}

// A greedy colouring of the free vertices (fixed vertices never move and need none): no two
// adjacent free vertices share a colour. Kept valid across flips by recolouring an endpoint of
// each new edge that joins two vertices of one colour.
class Coloring {
 public:
  //! side: per vertex 0 or 1 (see members()); empty = all 0.
  Coloring(const HalfedgeMesh& m, const std::vector<std::uint8_t>& free, std::vector<std::uint8_t> side)
      : m_(m), free_(free), side_(std::move(side)) {
    color_.assign(m.vertices_size(), kNoColor);
    for (Index v = 0; v < m.vertices_size(); ++v)
      if (free[v]) color_[v] = smallest_free_color(v);
    // Visited in class order, so each class comes out sorted.
    for (const int half : {0, 1})
      for (Index v = 0; v < m.vertices_size(); ++v)
        if (color_[v] != kNoColor && side_of(v) == half) {
          if (color_[v] >= classes_.size()) classes_.resize(std::size_t{color_[v]} + 1);
          classes_[color_[v]].push_back(v);
        }
  }

  //! Repairs the colouring after flips; `flipped` holds the new edges' half-edges. A recoloured
  //! vertex moves from one sorted class to the other (a few per call: cheaper than rebuilding
  //! the classes).
  void repair(const std::vector<Index>& flipped) {
    const auto in_order = [this](Index a, Index b) { return before(a, b); };
    for (Index h : flipped) {
      const Index a = m_.from_vertex(h), b = m_.to_vertex(h);
      if (!free_[a] || !free_[b] || color_[a] != color_[b]) continue;
      const Index v = std::max(a, b);
      std::vector<Index>& from = classes_[color_[v]];
      from.erase(std::lower_bound(from.begin(), from.end(), v, in_order));
      color_[v] = kNoColor;
      color_[v] = smallest_free_color(v);
      if (color_[v] >= classes_.size()) classes_.resize(std::size_t{color_[v]} + 1);
      std::vector<Index>& to = classes_[color_[v]];
      to.insert(std::lower_bound(to.begin(), to.end(), v, in_order), v);
    }
    while (!classes_.empty() && classes_.back().empty()) classes_.pop_back();
  }

  [[nodiscard]] std::size_t classes() const { return classes_.size(); }
  //! The vertices of colour class k: those of side 0 ascending, then those of side 1 ascending.
  [[nodiscard]] std::span<const Index> members(std::size_t k) const { return classes_[k]; }

 private:
  [[nodiscard]] int side_of(Index v) const { return side_.empty() ? 0 : side_[v]; }
  // The order within a class: by side, then by number.
  [[nodiscard]] bool before(Index a, Index b) const {
    const int sa = side_of(a), sb = side_of(b);
    return sa != sb ? sa < sb : a < b;
  }

  std::uint16_t smallest_free_color(Index v) {
    used_.clear();
    m_.for_each_outgoing(v, [&](Index h) {
      const std::uint16_t c = color_[m_.to_vertex(h)];
      if (c != kNoColor) used_.push_back(c);
    });
    std::sort(used_.begin(), used_.end());
    std::uint16_t c = 0;
    for (std::uint16_t u : used_) {
      if (u == c)
        ++c;
      else if (u > c)
        break;
    }
    return c;
  }

  const HalfedgeMesh& m_;
  const std::vector<std::uint8_t>& free_;
  std::vector<std::uint8_t> side_;
  std::vector<std::uint16_t> color_;
  std::vector<std::vector<Index>> classes_;
  std::vector<std::uint16_t> used_;
};

std::size_t chunks_of(std::size_t n) { return (n + kChunk - 1) / kChunk; }

// Jacobi only: undoes moves, in a fixed serial order, until no triangle that agreed with R
// before the pass disagrees after it (now with all neighbours at their new positions). The
// faces to look at are found in parallel; usually there are none. Returns the number undone.
std::size_t undo_folding_moves(const EvolvingMesh& e, const ReferenceMesh& r, WorkerPool& pool,
                               std::vector<SurfacePoint>& next_refs, std::vector<Vec3>& next_positions,
                               std::vector<Outcome>& outcome, std::vector<std::vector<Index>>& scratch) {
  const HalfedgeMesh& m = e.mesh;
  auto normal = [&](const SurfacePoint& a, const SurfacePoint& b, const SurfacePoint& c) {
    return r.face_normals[a.face] + r.face_normals[b.face] + r.face_normals[c.face];
  };
  auto moved = [&](Index v) { return outcome[v] == Outcome::moved; };
  // A face folds if it agreed before the pass and does not with the new positions.
  auto folds = [&](Index f) {
    const auto t = m.face_vertices(f);
    if (!moved(t[0]) && !moved(t[1]) && !moved(t[2])) return false;
    if (agrees_with_reference(next_positions[t[0]], next_positions[t[1]], next_positions[t[2]],
                              normal(next_refs[t[0]], next_refs[t[1]], next_refs[t[2]])))
      return false;
    return agrees_with_reference(e.positions[t[0]], e.positions[t[1]], e.positions[t[2]],
                                 normal(e.refs[t[0]], e.refs[t[1]], e.refs[t[2]]));
  };
  const std::size_t nf = m.faces_size();
  const std::size_t tasks = (nf + 1023) / 1024;
  scratch.resize(tasks);
  pool.run(tasks, [&](std::size_t task, int) {
    scratch[task].clear();
    const std::size_t end = std::min(nf, (task + 1) * 1024);
    for (std::size_t f = task * 1024; f < end; ++f)
      if (!m.is_deleted_face(static_cast<Index>(f)) && folds(static_cast<Index>(f)))
        scratch[task].push_back(static_cast<Index>(f));
  });
  std::vector<Index> bad;
  for (const auto& s : scratch) bad.insert(bad.end(), s.begin(), s.end());
  std::size_t undone = 0;
  std::vector<Index> undone_now;
  while (!bad.empty()) {
    undone_now.clear();
    for (Index f : bad) {
      if (!folds(f)) continue;  // an earlier undo in this round already fixed it
      for (Index v : m.face_vertices(f)) {
        if (!moved(v)) continue;
        next_refs[v] = e.refs[v];
        next_positions[v] = e.positions[v];
        outcome[v] = Outcome::folded;
        undone_now.push_back(v);
        ++undone;
      }
    }
    // Undoing a move changes only the faces around that vertex.
    bad.clear();
    for (Index v : undone_now)
      m.for_each_outgoing(v, [&](Index h) {
        const Index f = m.face(h);
        if (f != HalfedgeMesh::kInvalid && folds(f)) bad.push_back(f);
      });
    std::sort(bad.begin(), bad.end());
    bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
  }
  return undone;
}

}  // namespace

RelaxStats relax(EvolvingMesh& mesh, const ReferenceMesh& reference, const RelaxOptions& options) {
  using Clock = std::chrono::steady_clock;
  auto seconds_since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const auto setup_start = Clock::now();
  validate(mesh, reference, options);
  RelaxStats stats;
  relaxation::RelocatorOptions relocator_options;
  relocator_options.patch_cache_bytes =
      std::min<std::size_t>(options.patch_cache_mb, std::numeric_limits<std::size_t>::max() >> 20U) << 20U;
  const auto relocator = relaxation::make_relocator(options.relocation, reference, relocator_options);
  WorkerPool pool(options.threads);
  std::vector<Workspace> workspaces(static_cast<std::size_t>(pool.size()));

  const Index nv = mesh.mesh.vertices_size();
  mesh.update_positions(reference);  // establish I0 even if the caller moved positions
  const std::vector<std::uint8_t> free = free_vertices(mesh);

  // ρ = d^exponent per vertex, kept in step with the surface points. With constant density
  // (uniform remeshing) the weight cancels from the centroid and is not evaluated at all.
  const bool constant_density = options.density_exponent == 0.0 ||
                                std::all_of(reference.density.begin(), reference.density.end(),
                                            [&](double d) { return d == reference.density.front(); });
  std::vector<double> rho;
  auto weight = [&](const SurfacePoint& p) {
    const double d = reference.density_at(p);
    return options.density_exponent == 2.0 ? d * d : std::pow(d, options.density_exponent);
  };
  auto update_rho = [&] {
    pool.run(chunks_of(nv), [&](std::size_t c, int) {
      const std::size_t end = std::min<std::size_t>(nv, (c + 1) * kChunk);
      for (std::size_t v = c * kChunk; v < end; ++v)
        rho[v] = mesh.refs[v].face < reference.num_faces() ? weight(mesh.refs[v]) : 0.0;
    });
  };
  if (!constant_density) {
    rho.assign(nv, 0.0);
    update_rho();
  }
  const Index num_reference_faces = reference.num_faces();
  auto prefetch_face = [&](Index f) {
    if (f >= num_reference_faces) return;
    __builtin_prefetch(&reference.faces[f]);
    __builtin_prefetch(&reference.face_normals[f]);
    __builtin_prefetch(&reference.across[face_edge(f, 0)]);
  };
  auto prefetch_corners = [&](Index f) {
    if (f >= num_reference_faces) return;
    for (const Index corner : reference.faces[f]) __builtin_prefetch(&reference.positions[corner]);
  };
  // face_normals[refs[v].face] per vertex, for the kernel's rings (see Kernel).
  std::vector<Vec3> vertex_face_normals(nv);
  auto face_normal_of = [&](const SurfacePoint& p) {
    return p.face < reference.num_faces() ? reference.face_normals[p.face] : Vec3{};
  };
  auto update_face_normals = [&] {
    pool.run(chunks_of(nv), [&](std::size_t c, int) {
      const std::size_t end = std::min<std::size_t>(nv, (c + 1) * kChunk);
      for (std::size_t v = c * kChunk; v < end; ++v) vertex_face_normals[v] = face_normal_of(mesh.refs[v]);
    });
  };
  update_face_normals();
  // Error pins: per vertex, the input point it is tethered to and the squared tether length.
  std::vector<Vec3> tether;
  std::vector<double> tether_r2;
  if (options.pin_far_ratio > 0.0 || options.snap_far_ratio > 0.0) {
    tether.assign(nv, Vec3{});
    tether_r2.assign(nv, -1.0);
  }
  const Kernel kernel{mesh.mesh,
                      reference,
                      *relocator,
                      constant_density ? nullptr : &rho,
                      options.over_relaxation,
                      options.ring_centroid_fallback,
                      options.sliver_guard_deg > 0.0
                          ? std::pow(std::sin(options.sliver_guard_deg * std::numbers::pi / 180.0), 2)
                          : 0.0,
                      vertex_face_normals.data(),
                      tether.empty() ? nullptr : tether.data(),
                      tether.empty() ? nullptr : tether_r2.data(),
                      std::pow(std::sin(options.odt_guard_deg * std::numbers::pi / 180.0), 2)};
  const bool colored = options.ordering == RelaxOrdering::colored;

  relaxation::FlipScratch flip_scratch;
  relaxation::MeshBvh mesh_bvh;  // E's BVH for the pins, the snap and the gap repair, refitted between passes
  std::vector<Index> flipped;
  std::optional<Coloring> coloring;
  // Halves only where the order within a class cannot matter: the patch relocator's cache learns
  // in processing order.
  if (colored)
    coloring.emplace(mesh.mesh, free,
                     relocator->publish_interval() == 0 ? halves(mesh, free) : std::vector<std::uint8_t>{});
  std::optional<relaxation::FeatureRelaxer> feature_relaxer;  // set up below
  auto flip = [&] {
    const auto t0 = Clock::now();
    flipped.clear();
    const std::size_t flips = relaxation::restore_delaunay_parallel(
        mesh.mesh, mesh.positions, pool, flip_scratch, colored ? &flipped : nullptr);
    stats.flips += flips;
    if (flips > 0 && feature_relaxer) feature_relaxer->connectivity_changed();
    if (colored && !flipped.empty()) coloring->repair(flipped);
    return seconds_since(t0);
  };

  // Jacobi buffers.
  std::vector<SurfacePoint> next_refs;
  std::vector<Vec3> next_positions;
  std::vector<Outcome> outcome;
  std::vector<double> step;
  std::vector<std::uint8_t> barrier;
  std::vector<std::vector<Index>> fold_scratch;
  if (!colored) {
    next_refs.resize(nv);
    next_positions.resize(nv);
    outcome.assign(nv, Outcome::fixed);
    step.assign(nv, 0.0);
    barrier.assign(nv, 0);
  }
  std::vector<ChunkStats> chunk_stats;

  std::vector<Index> feature_moved;
  relaxation::FeatureStepOptions feature_step;
  if (options.feature_relaxation != relaxation::FeatureRelaxation::frozen) {
    feature_relaxer.emplace(mesh, reference, options.feature_relaxation, options.feature_kink_barrier_deg);
    stats.feature_movable = feature_relaxer->movable();
    feature_step.line_omega = options.over_relaxation;
    feature_step.density_exponent = options.density_exponent;
    feature_step.sliver_sin2 = kernel.sliver_sin2;
  }

  // Error snap (relax/error_pins.h): after the last iteration, passes of snap_far_points. Each
  // snap is settled: the neighbours of the snapped vertex whose fans have an angle below
  // snap_polish_deg are polished (without new far points), and the snap is undone unless every
  // triangle at the vertex and at the neighbours keeps snap_min_angle_deg. Snapped vertices
  // stay where they are from then on (a zero tether).
  std::vector<std::uint8_t> snapped;
  std::vector<std::array<Index, 2>> unsnapped;  // the snap's failures, for the gap repair
  auto run_snap = [&] {
    snapped.assign(nv, 0);
    const HalfedgeMesh& m = mesh.mesh;
    relaxation::ErrorProbe probe(reference, &pool);
    const double keep_sin2 = std::pow(std::sin(options.snap_min_angle_deg * std::numbers::pi / 180.0), 2);
    const double polish_sin2 = std::pow(std::sin(options.snap_polish_deg * std::numbers::pi / 180.0), 2);
    auto fan_min = [&](Index u) {
      double worst = std::numeric_limits<double>::infinity();
      m.for_each_outgoing(u, [&](Index h) {
        worst = std::min(worst, min_angle_sin2(mesh.positions[u], mesh.positions[m.to_vertex(h)],
                                               mesh.positions[m.to_vertex(m.next(h))]));
      });
      return worst;
    };
    struct Saved {
      Index v;
      SurfacePoint ref;
      Vec3 position;
    };
    std::vector<Saved> saved;
    std::vector<Index> ring;
    auto move = [&](Index u, const SurfacePoint& ref, const Vec3& position) {
      mesh.refs[u] = ref;
      mesh.positions[u] = position;
      vertex_face_normals[u] = face_normal_of(ref);
      if (!constant_density) rho[u] = weight(ref);
    };
    // Called with v already on its target (its old place in `before`).
    auto settle = [&](Index v, const SurfacePoint& before_ref, const Vec3& before_position) {
      vertex_face_normals[v] = face_normal_of(mesh.refs[v]);
      if (!constant_density) rho[v] = weight(mesh.refs[v]);
      saved.clear();
      ring.clear();
      m.for_each_outgoing(v, [&](Index h) { ring.push_back(m.to_vertex(h)); });
      for (int pass = 0; pass < kSnapPolishPasses; ++pass) {
        bool any = false;
        for (const Index u : ring) {
          if (!free[u] || snapped[u] || fan_min(u) >= polish_sin2) continue;
          Proposal p;
          if (!kernel.polish(u, mesh.refs.data(), mesh.positions.data(), workspaces[0], p)) continue;
          double spokes = 0.0;
          int valence = 0;
          m.for_each_outgoing(u, [&](Index h) {
            spokes += norm(mesh.positions[m.to_vertex(h)] - mesh.positions[u]);
            ++valence;
          });
          const double allowed = options.snap_far_ratio * spokes / std::max(valence, 1);
          if (probe.worst_increase(mesh, u, p.position, p.ref.face) > allowed * allowed) continue;
          saved.push_back({u, mesh.refs[u], mesh.positions[u]});
          move(u, p.ref, p.position);
          any = true;
        }
        if (!any) break;
      }
      bool keep = fan_min(v) >= keep_sin2;
      for (std::size_t k = 0; k < saved.size() && keep; ++k) keep = fan_min(saved[k].v) >= keep_sin2;
      if (keep) {
        stats.polished += saved.size();
        return true;
      }
      for (auto it = saved.rbegin(); it != saved.rend(); ++it) move(it->v, it->ref, it->position);
      move(v, before_ref, before_position);
      return false;
    };
    for (int pass = 0; pass < kSnapPasses; ++pass) {
      const relaxation::SnapStats snap = relaxation::snap_far_points(
          mesh, reference, free, snapped, options.snap_far_ratio,
          static_cast<std::size_t>(options.snap_max_share * mesh.mesh.num_vertices()),
          options.snap_move_angle_deg, options.snap_gain, settle, pool, &mesh_bvh);
      stats.snapped += snap.snapped;
      unsnapped = snap.failed;
      if (snap.snapped == 0) break;
      if (options.flip_between_iterations) stats.seconds_flips += flip();
    }
    for (Index v = 0; v < nv; ++v)
      if (snapped[v]) {
        tether[v] = mesh.positions[v];
        tether_r2[v] = 0.0;
      }
    update_face_normals();
    if (!constant_density) update_rho();
  };

  // A parallel pass over `chunks` chunks, in waves of a fixed number of chunks when the relocator
  // learns as it goes (patches): what a wave built is published before the next starts, so each
  // vertex sees the same cache for any thread count, and the later waves reuse the earlier ones'
  // patches.
  const std::size_t wave_vertices = relocator->publish_interval();
  const std::size_t wave_chunks = wave_vertices > 0 ? std::max<std::size_t>(1, wave_vertices / kChunk) : 0;
  auto run_waves = [&](std::size_t chunks, const auto& body) {
    if (wave_chunks == 0) {
      pool.run(chunks, body);
      return;
    }
    for (std::size_t first = 0; first < chunks; first += wave_chunks) {
      pool.run(std::min(wave_chunks, chunks - first),
               [&](std::size_t c, int thread) { body(first + c, thread); });
      relocator->publish();
    }
  };

  // With more than one thread, a chunk's moves are stored together at its end (no vertex of a
  // class reads another of it, so the result is the same): stores between the steps, into cache
  // lines that another thread has read, made the two-thread Lloyd phase 3-6% slower. With one
  // thread the copy costs 1.5-2.5%.
  const bool batch_moves = pool.size() > 1;
  auto store = [&](Index v, const SurfacePoint& ref, const Vec3& position) {
    mesh.refs[v] = ref;
    mesh.positions[v] = position;
    vertex_face_normals[v] = face_normal_of(ref);
    if (!constant_density) rho[v] = weight(ref);
  };

  stats.seconds_setup = seconds_since(setup_start);
  // A pass that finds no far input vertex ends the pinning: the relaxation only smooths from
  // then on, and on meshes without thin tips (most CAD models) the later passes cost time for
  // nothing.
  bool pinning = options.pin_far_ratio > 0.0;
  for (int it = 0; it < options.iterations; ++it) {
    if (options.flip_between_iterations) stats.seconds_flips += flip();
    if (pinning && pin_pass(it, options.iterations)) {
      const auto pins_start = Clock::now();
      const relaxation::PinStats pins =
          relaxation::pin_far_points(mesh, reference, free, tether, tether_r2, options.pin_far_ratio,
                                     options.pin_tether, options.pin_min_angle_deg, pool, &mesh_bvh);
      stats.pinned += pins.pinned;
      ++stats.pin_passes;
      pinning = pins.candidates > 0;
      if (pins.pinned > 0) {
        update_face_normals();
        if (!constant_density) update_rho();
        if (options.flip_between_iterations) flip();
      }
      stats.seconds_pins += seconds_since(pins_start);
    }
    // The last odt_iterations iterations take the ODT step instead of the Lloyd step.
    const bool odt_step = it >= options.iterations - options.odt_iterations;
    const auto t0 = Clock::now();
    if (colored) {
      // Chunks of each colour class, numbered across classes in class order.
      std::size_t total_chunks = 0;
      for (std::size_t k = 0; k < coloring->classes(); ++k)
        total_chunks += chunks_of(coloring->members(k).size());
      chunk_stats.assign(total_chunks, ChunkStats{});
      std::size_t first_chunk = 0;
      for (std::size_t k = 0; k < coloring->classes(); ++k) {
        const std::span<const Index> members = coloring->members(k);
        const std::size_t chunks = chunks_of(members.size());
        run_waves(chunks, [&](std::size_t c, int thread) {
          Workspace& w = workspaces[static_cast<std::size_t>(thread)];
          relocator->begin_batch();
          // Counted locally and stored once: neighbouring chunks' counters share cache lines.
          ChunkStats cs;
          const std::size_t end = std::min(members.size(), (c + 1) * kChunk);
          for (std::size_t i = c * kChunk; i < end; ++i) {
            const Index v = members[i];
            // The relocation of a vertex starts with a few dependent loads from R (its face,
            // the face's corners, normal and neighbours) that miss the cache on large meshes:
            // fetch them for the next vertices of this chunk (written only by this task) early.
            if (i + 2 < end) prefetch_face(mesh.refs[members[i + 2]].face);
            if (i + 1 < end) prefetch_corners(mesh.refs[members[i + 1]].face);
            Proposal p;
            const Outcome o = kernel.step(odt_step, v, mesh.refs.data(), mesh.positions.data(), w, p);
            cs.count(o, p);
            if (o != Outcome::moved) continue;
            if (batch_moves) {
              w.moves.push_back({v, p.ref, p.position});
            } else {
              store(v, p.ref, p.position);
            }
          }
          for (const Move& m : w.moves) store(m.v, m.ref, m.position);
          w.moves.clear();
          chunk_stats[first_chunk + c] = cs;
        });
        first_chunk += chunks;
      }
    } else {
      run_waves(chunks_of(nv), [&](std::size_t c, int thread) {
        Workspace& w = workspaces[static_cast<std::size_t>(thread)];
        relocator->begin_batch();
        const std::size_t end = std::min<std::size_t>(nv, (c + 1) * kChunk);
        for (std::size_t i = c * kChunk; i < end; ++i) {
          const auto v = static_cast<Index>(i);
          Proposal p;
          const Outcome o = free[v] ? kernel.step(odt_step, v, mesh.refs.data(), mesh.positions.data(), w, p)
                                    : Outcome::fixed;
          outcome[v] = o;
          step[v] = p.step;
          barrier[v] = p.barrier ? 1 : 0;
          next_refs[v] = o == Outcome::moved ? p.ref : mesh.refs[v];
          next_positions[v] = o == Outcome::moved ? p.position : mesh.positions[v];
        }
      });
      undo_folding_moves(mesh, reference, pool, next_refs, next_positions, outcome, fold_scratch);
      chunk_stats.assign(chunks_of(nv), ChunkStats{});
      for (std::size_t c = 0; c < chunk_stats.size(); ++c) {
        const std::size_t end = std::min<std::size_t>(nv, (c + 1) * kChunk);
        for (std::size_t v = c * kChunk; v < end; ++v) {
          Proposal p;
          p.step = step[v];
          p.barrier = barrier[v] != 0;
          chunk_stats[c].count(outcome[v], p);
        }
      }
      mesh.refs.swap(next_refs);
      mesh.positions.swap(next_positions);
      update_face_normals();
      if (!constant_density) update_rho();
    }
    stats.seconds_lloyd += seconds_since(t0);
    if (feature_relaxer) {
      // After the surface vertices, in colour classes of their own (a fixed order for any threads).
      const auto features_start = Clock::now();
      feature_moved.clear();
      feature_relaxer->step(mesh, feature_step, feature_moved, &pool);
      stats.feature_moves += feature_moved.size();
      for (Index v : feature_moved) {
        vertex_face_normals[v] = face_normal_of(mesh.refs[v]);
        if (!constant_density) rho[v] = weight(mesh.refs[v]);
      }
      stats.seconds_features += seconds_since(features_start);
    }
    std::size_t moved = 0;
    double step_sum = 0.0;
    for (const ChunkStats& cs : chunk_stats) {
      moved += cs.moved;
      step_sum += cs.step_sum;
      stats.skipped += cs.skipped;
      stats.blocked_by_barrier += cs.barrier;
      stats.rejected_folds += cs.folded;
    }
    stats.moves += moved;
    stats.mean_step_over_edge = moved > 0 ? step_sum / static_cast<double>(moved) : 0.0;
    stats.iterations_done = it + 1;
    if (options.progress && !options.progress(it + 1, options.iterations)) {
      stats.relocation = relocator->stats();
      return stats;
    }
  }
  if (options.flip_between_iterations && options.iterations > 0) stats.seconds_flips += flip();
  if (options.snap_far_ratio > 0.0 && options.iterations > 0) {
    const auto snap_start = Clock::now();
    run_snap();
    stats.seconds_snap = seconds_since(snap_start);
  }
  if (options.polish_below_deg > 0.0 && options.iterations > 0) {
    const auto polish_start = Clock::now();
    // Serial repair passes over the vertices of triangles thinner than the limit (few, if any).
    const double limit = std::pow(std::sin(options.polish_below_deg * std::numbers::pi / 180.0), 2);
    std::vector<Index> thin;
    for (int pass = 0; pass < kPolishPasses; ++pass) {
      thin.clear();
      const HalfedgeMesh& m = mesh.mesh;
      for (Index f = 0; f < m.faces_size(); ++f) {
        if (m.is_deleted_face(f)) continue;
        const auto t = m.face_vertices(f);
        if (min_angle_sin2(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]) >= limit)
          continue;
        for (Index v : t)
          if (free[v]) thin.push_back(v);
      }
      std::sort(thin.begin(), thin.end());
      thin.erase(std::unique(thin.begin(), thin.end()), thin.end());
      std::size_t improved = 0;
      for (Index v : thin) {
        Proposal p;
        if (!kernel.polish(v, mesh.refs.data(), mesh.positions.data(), workspaces[0], p)) continue;
        mesh.refs[v] = p.ref;
        mesh.positions[v] = p.position;
        vertex_face_normals[v] = face_normal_of(p.ref);
        if (!constant_density) rho[v] = weight(p.ref);
        ++improved;
      }
      stats.polished += improved;
      relocator->publish();
      if (improved == 0) break;
      if (options.flip_between_iterations) flip();
    }
    stats.seconds_polish = seconds_since(polish_start);
  }
  // Gap repair (relax/gap_repair.h): last, so that no Delaunay restoration undoes its flips.
  if (options.gap_far_ratio > 0.0 && options.iterations > 0) {
    const auto gaps_start = Clock::now();
    if (snapped.empty()) snapped.assign(nv, 0);
    const relaxation::GapStats gaps = relaxation::repair_gaps(
        mesh, reference, free, snapped, options.gap_far_ratio,
        static_cast<std::size_t>(options.gap_max_share * mesh.mesh.num_vertices()), options.gap_min_angle_deg,
        options.gap_gain, options.gap_nudge_deg, unsnapped, pool, &mesh_bvh);
    stats.gap_flips += gaps.flips + gaps.input_flips;
    stats.gap_moves += gaps.moves + gaps.input_moves;
    stats.seconds_gaps = seconds_since(gaps_start);
  }
  stats.relocation = relocator->stats();
  return stats;
}

}  // namespace isoremesh
