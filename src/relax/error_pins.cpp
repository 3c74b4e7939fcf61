// Error pins: see error_pins.h.
#include "relax/error_pins.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "isoremesh/metrics.h"
#include "relax/ball_grid.h"
#include "relax/triangle_guards.h"

namespace isoremesh::relaxation {

namespace {

constexpr std::size_t kChunk = 1024;
constexpr std::size_t kMaxTries = 6;   // nearest free vertices tried per candidate
constexpr double kMaxTurnCos2 = 0.25;  // cos² 60°: a snap may turn a triangle by less than this
// Error snap: after a candidate failed, those at least kFocusShare times as far as the first
// failed one, or within kFocusReach of its edge lengths from a failed one, are still tried.
constexpr double kFocusShare = 0.9;
constexpr double kFocusReach = 2.0;
// Moves whose error is measured per snap pass: at least this many, or this many per allowed snap.
// On the shared meshes a pass measures at most 69; the rim of a cone fanned from one apex (16,384
// input vertices on the rim, 2000 output vertices) made 8071 measurements, each gathering the
// rim's vertices within a spoke.
constexpr std::size_t kMinTriesPerPass = 256;
constexpr std::size_t kTriesPerSnap = 8;
// A probe region of at least this many vertices of R is measured in two halves on the pool.
constexpr std::size_t kParallelRegion = 48;

// The vertices of R off its boundary and feature lines that no triangle of the current mesh
// covers within `ratio` times its mean edge length, farthest first (ties by index), each with
// its distance, the nearest triangle (a face of the half-edge mesh) and that triangle's mean edge
// length h.
struct FarPoint {
  double distance = 0.0;
  Index vertex = kInvalidIndex;
  Index face = kInvalidIndex;
  double h = 0.0;
};

std::vector<FarPoint> far_points(const EvolvingMesh& e, const ReferenceMesh& r, double ratio,
                                 WorkerPool& pool, MeshBvh& index) {
  std::vector<FarPoint> result;
  const HalfedgeMesh& m = e.mesh;
  // The current mesh as triangles, with the half-edge face of each.
  index.update(e);
  const TriangleMesh& current = index.triangles();
  const std::vector<Index>& face_of_triangle = index.face_of_triangle();
  if (current.faces.empty()) return result;
  const TriangleBvh& bvh = index.bvh();

  auto mean_edge = [&](const Triangle& t) {
    const Vec3 &a = e.positions[t[0]], &b = e.positions[t[1]], &c = e.positions[t[2]];
    return (norm(b - a) + norm(c - b) + norm(a - c)) / 3.0;
  };
  std::vector<Index> triangle_of_face(m.faces_size(), kInvalidIndex);
  std::vector<double> limit(current.faces.size());
  for (Index k = 0; k < current.faces.size(); ++k) {
    triangle_of_face[face_of_triangle[k]] = k;
    limit[k] = ratio * mean_edge(current.faces[k]);
  }
  auto distance_to = [&](Index k, const Vec3& p) {
    const Triangle& t = current.faces[k];
    return norm(closest_point_on_triangle(p, e.positions[t[0]], e.positions[t[1]], e.positions[t[2]]) - p);
  };

  // A vertex of R is covered if a triangle lies within `limit` of it. The vertices of R come in
  // a coherent order (pre-processing), so the triangle that covered the previous vertex or one
  // of its three neighbours usually covers the next one too; only the others need the BVH. Fixed
  // chunks, each starting without a hint: the result does not depend on the thread count.
  const Index nr = r.num_vertices();
  std::vector<double> distance(nr, 0.0);
  std::vector<Index> nearest(nr, kInvalidIndex);
  pool.run((nr + kChunk - 1) / kChunk, [&](std::size_t c, int) {
    const Index end = static_cast<Index>(std::min<std::size_t>(nr, (c + 1) * kChunk));
    Index hint = kInvalidIndex;
    for (auto i = static_cast<Index>(c * kChunk); i < end; ++i) {
      if (r.vertex_face[i] == kInvalidIndex) continue;
      const Vec3& p = r.positions[i];
      if (hint != kInvalidIndex) {
        if (distance_to(hint, p) <= limit[hint]) continue;
        const Index h0 = m.face_halfedge(face_of_triangle[hint]);
        Index covering = kInvalidIndex;
        for (Index h = h0, k = 0; k < 3 && covering == kInvalidIndex; h = m.next(h), ++k) {
          const Index g = m.face(HalfedgeMesh::opposite(h));
          if (g == HalfedgeMesh::kInvalid) continue;
          const Index t = triangle_of_face[g];
          if (t != kInvalidIndex && distance_to(t, p) <= limit[t]) covering = t;
        }
        if (covering != kInvalidIndex) {
          hint = covering;
          continue;
        }
      }
      const TriangleBvh::Hit hit = bvh.closest(p, hint);
      hint = hit.face;
      if (hit.distance > limit[hit.face]) {
        distance[i] = hit.distance;
        nearest[i] = hit.face;
      }
    }
  });

  // Vertices on R's boundary or feature lines are left to the feature sampling: an interior
  // vertex moved onto them would sit on a line the mesh does not follow.
  std::vector<std::uint8_t> on_feature(nr, 0);
  for (Index fe = 0; fe < r.feature.size(); ++fe) {
    if (!r.feature[fe]) continue;
    const Triangle& t = r.faces[face_of(fe)];
    on_feature[t[static_cast<std::size_t>(edge_of(fe))]] = 1;
    on_feature[t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)]] = 1;
  }
  for (Index i = 0; i < nr; ++i)
    if (nearest[i] != kInvalidIndex && !on_feature[i])
      result.push_back({distance[i], i, face_of_triangle[nearest[i]], mean_edge(current.faces[nearest[i]])});
  std::sort(result.begin(), result.end(), [](const FarPoint& a, const FarPoint& b) {
    return a.distance > b.distance || (a.distance == b.distance && a.vertex < b.vertex);
  });
  return result;
}

// The mean edge length of face f of the mesh.
double mean_edge(const EvolvingMesh& e, Index f) {
  const auto t = e.mesh.face_vertices(f);
  const Vec3 &a = e.positions[t[0]], &b = e.positions[t[1]], &c = e.positions[t[2]];
  return (norm(b - a) + norm(c - b) + norm(a - c)) / 3.0;
}

// The median of the candidates' h: the cell size of the grids that find the balls of a pass near
// a candidate.
double median_h(const std::vector<FarPoint>& candidates) {
  if (candidates.empty()) return 0.0;
  std::vector<double> h(candidates.size());
  std::transform(candidates.begin(), candidates.end(), h.begin(), [](const FarPoint& c) { return c.h; });
  const auto middle = h.begin() + static_cast<std::ptrdiff_t>(h.size() / 2);
  std::nth_element(h.begin(), middle, h.end());
  return *middle;
}

// The free vertices of face f and their neighbours, accepted by `keep`, nearest to p first.
template <class Keep>
void nearby_vertices(const EvolvingMesh& e, Index f, const Vec3& p, Keep&& keep, std::vector<Index>& near) {
  const HalfedgeMesh& m = e.mesh;
  near.clear();
  for (Index v : m.face_vertices(f)) {
    near.push_back(v);
    m.for_each_outgoing(v, [&](Index hh) { near.push_back(m.to_vertex(hh)); });
  }
  std::sort(near.begin(), near.end());
  near.erase(std::unique(near.begin(), near.end()), near.end());
  near.erase(std::remove_if(near.begin(), near.end(), [&](Index v) { return !keep(v); }), near.end());
  std::sort(near.begin(), near.end(), [&](Index a, Index b) {
    const double da = squared_norm(e.positions[a] - p), db = squared_norm(e.positions[b] - p);
    return da < db || (da == db && a < b);
  });
}

}  // namespace

PinStats pin_far_points(EvolvingMesh& e, const ReferenceMesh& r, const std::vector<std::uint8_t>& free,
                        std::vector<Vec3>& tether, std::vector<double>& tether_r2, double ratio,
                        double tether_length, double min_angle_deg, WorkerPool& pool, MeshBvh* index) {
  PinStats stats;
  const HalfedgeMesh& m = e.mesh;
  MeshBvh own_index;
  const std::vector<FarPoint> candidates = far_points(e, r, ratio, pool, index ? *index : own_index);
  stats.candidates = candidates.size();

  const double floor_sin2 = std::pow(std::sin(min_angle_deg * std::numbers::pi / 180.0), 2);
  std::vector<Vec3> pins;  // positions pinned in this pass
  std::vector<double> pin_radius;
  BallGrid pin_grid(median_h(candidates));
  std::vector<Index> near;
  std::vector<Vec3> ring;
  std::vector<Index> ring_vertices;
  for (const FarPoint& c : candidates) {
    const Index i = c.vertex;
    const Vec3& p = r.positions[i];
    const double h = mean_edge(e, c.face);  // with the pins of this pass so far
    if (pin_grid.any_near(p, [&](std::uint32_t k) { return norm(pins[k] - p) < pin_radius[k]; })) continue;
    // Free, untethered vertices of the nearest triangle and their neighbours, nearest first.
    nearby_vertices(
        e, c.face, p, [&](Index v) { return free[v] && tether_r2[v] < 0.0; }, near);
    const SurfacePoint target = r.vertex_point(i);
    const Vec3 n_target = r.face_normals[target.face];
    // The nearest of the few nearest free vertices whose fan at p neither folds nor has an
    // angle below the floor.
    Index best = kInvalidIndex;
    for (std::size_t k = 0; k < near.size() && k < kMaxTries; ++k) {
      const Index v = near[k];
      ring.clear();
      ring_vertices.clear();
      m.for_each_outgoing(v, [&](Index hh) {
        ring_vertices.push_back(m.to_vertex(hh));
        ring.push_back(e.positions[m.to_vertex(hh)]);
      });
      bool ok = !ring.empty();
      for (std::size_t j = 0; j < ring.size() && ok; ++j) {
        const std::size_t jn = j + 1 < ring.size() ? j + 1 : 0;
        const Vec3 reference_normal = n_target + r.face_normals[e.refs[ring_vertices[j]].face] +
                                      r.face_normals[e.refs[ring_vertices[jn]].face];
        ok = dot(cross(ring[j] - p, ring[jn] - p), reference_normal) > 0.0 &&
             min_angle_sin2(p, ring[j], ring[jn]) >= floor_sin2;
      }
      if (ok) {
        best = v;
        break;
      }
    }
    if (best == kInvalidIndex) continue;
    e.refs[best] = target;
    e.positions[best] = r.point(target);
    tether[best] = e.positions[best];
    tether_r2[best] = (tether_length * h) * (tether_length * h);
    pin_grid.insert(p, h, static_cast<std::uint32_t>(pins.size()));
    pins.push_back(p);
    pin_radius.push_back(h);
    ++stats.pinned;
  }
  return stats;
}

ErrorProbe::ErrorProbe(const ReferenceMesh& r, WorkerPool* pool) : r_(r), walk_(r), pool_(pool) {}

const std::vector<Index>& ErrorProbe::gather(Index start_a, Index start_b, const Vec3& centre_a,
                                             double radius_a, const Vec3& centre_b, double radius_b) {
  const double ra2 = radius_a * radius_a, rb2 = radius_b * radius_b;
  return walk_.gather({start_a, start_b}, [&](const Vec3& q) {
    return squared_norm(q - centre_a) <= ra2 || squared_norm(q - centre_b) <= rb2;
  });
}

double ErrorProbe::worst_increase(const EvolvingMesh& e, Index v, const Vec3& y, Index y_face) {
  const HalfedgeMesh& m = e.mesh;
  const Vec3 x = e.positions[v];
  ring_.clear();
  ring_positions_.clear();
  m.for_each_outgoing(v, [&](Index h) {
    ring_.push_back(m.to_vertex(h));
    ring_positions_.push_back(e.positions[m.to_vertex(h)]);
  });
  const std::size_t n = ring_.size();
  double reach_old = 0.0, reach_new = 0.0;
  for (const Vec3& w : ring_positions_) {
    reach_old = std::max(reach_old, squared_norm(w - x));
    reach_new = std::max(reach_new, squared_norm(w - y));
  }
  const std::vector<Index>& region =
      gather(e.refs[v].face, y_face, x, std::sqrt(reach_old), y, std::sqrt(reach_new));
  // The triangles around the fan: those at the ring vertices without v.
  rest_.clear();
  for (const Index u : ring_)
    m.for_each_outgoing(u, [&](Index h) {
      const Index f = m.face(h);
      if (f == HalfedgeMesh::kInvalid) return;
      const auto t = m.face_vertices(f);
      if (t[0] != v && t[1] != v && t[2] != v) rest_.push_back(f);
    });
  std::sort(rest_.begin(), rest_.end());
  rest_.erase(std::unique(rest_.begin(), rest_.end()), rest_.end());
  auto distance2 = [](const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
    return squared_norm(closest_point_on_triangle(q, a, b, c) - q);
  };
  // The largest increase over region[begin, end). A vertex counts or not on its own, so the
  // maximum over parts of the region is the maximum over all of it.
  auto scan = [&](std::size_t begin, std::size_t end) {
    double worst = 0.0;
    std::size_t nearest = 0;  // the new fan's triangle nearest to the last vertex looked at
    for (std::size_t i = begin; i < end; ++i) {
      const Index q = region[i];
      const Vec3& z = r_.positions[q];
      double d_old = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n; ++j) {
        const std::size_t jn = j + 1 < n ? j + 1 : 0;
        d_old = std::min(d_old, distance2(z, x, ring_positions_[j], ring_positions_[jn]));
      }
      // Only a vertex that is farther from the new fan than from the old one, and farther than
      // `worst`, can raise it: stop as soon as one of the new fan's triangles is near enough,
      // trying first the one nearest to the last vertex (the region's vertices come in walk
      // order). The minimum does not depend on the order.
      const double bound = std::max(worst, d_old);
      double d_new = std::numeric_limits<double>::infinity();
      bool near_new = false;
      const std::size_t first = nearest;
      for (std::size_t k = 0; k < n && !near_new; ++k) {
        const std::size_t j = first + k < n ? first + k : first + k - n;
        const std::size_t jn = j + 1 < n ? j + 1 : 0;
        const double d = distance2(z, y, ring_positions_[j], ring_positions_[jn]);
        if (d < d_new) {
          d_new = d;
          nearest = j;
        }
        near_new = !(d_new > bound);
      }
      if (near_new || !(d_new > bound)) continue;
      // Farther from the new fan; the triangles around decide whether from the mesh too.
      double d_rest = std::numeric_limits<double>::infinity();
      for (const Index f : rest_) {
        const auto t = m.face_vertices(f);
        d_rest = std::min(d_rest, distance2(z, e.positions[t[0]], e.positions[t[1]], e.positions[t[2]]));
        if (d_rest <= d_old) break;
      }
      if (d_rest > d_old) worst = std::max(worst, std::min(d_new, d_rest));
    }
    return worst;
  };
  if (pool_ == nullptr || pool_->size() < 2 || region.size() < kParallelRegion) return scan(0, region.size());
  std::array<double, 2> part{};
  const std::size_t half = region.size() / 2;
  pool_->run(2, [&](std::size_t k, int) { part[k] = k == 0 ? scan(0, half) : scan(half, region.size()); });
  return std::max(part[0], part[1]);
}

SnapStats snap_far_points(EvolvingMesh& e, const ReferenceMesh& r, const std::vector<std::uint8_t>& free,
                          std::vector<std::uint8_t>& snapped, double ratio, std::size_t max_snaps,
                          double min_angle_deg, double gain,
                          const std::function<bool(Index, const SurfacePoint&, const Vec3&)>& settle,
                          WorkerPool& pool, MeshBvh* index) {
  SnapStats stats;
  const HalfedgeMesh& m = e.mesh;
  MeshBvh own_index;
  const std::vector<FarPoint> candidates = far_points(e, r, ratio, pool, index ? *index : own_index);
  stats.candidates = candidates.size();
  if (candidates.empty()) return stats;

  const double floor_sin2 = std::pow(std::sin(min_angle_deg * std::numbers::pi / 180.0), 2);
  std::vector<Vec3> moved_to;  // the targets of this pass, each with its radius
  std::vector<double> moved_radius;
  std::vector<Vec3> failed;
  std::vector<double> failed_radius;
  double failed_distance = 0.0;
  const double cell = median_h(candidates);
  BallGrid moved_grid(cell);
  BallGrid failed_grid(kFocusReach * cell);
  std::vector<Index> near, ring;
  std::vector<Vec3> ring_positions;
  ErrorProbe probe(r, &pool);
  const std::size_t max_tries = std::max(kMinTriesPerPass, kTriesPerSnap * max_snaps);

  for (const FarPoint& c : candidates) {
    if (stats.snapped >= max_snaps || stats.tries >= max_tries) break;
    const Index i = c.vertex;
    const Vec3& p = r.positions[i];
    const bool covered = moved_grid.any_near(p, [&](std::uint32_t k) {
      return squared_norm(moved_to[k] - p) < moved_radius[k] * moved_radius[k];
    });
    if (covered) continue;  // the mesh around it changed; the next pass looks again
    // Once a candidate could not be snapped, it bounds the Hausdorff distance from below: snaps
    // elsewhere would cost triangle quality for nothing. Only candidates nearly as far, or
    // within two edge lengths of a failed one (whose snaps may cover it), are tried then.
    if (!failed.empty()) {
      const bool near_failed =
          c.distance >= kFocusShare * failed_distance || failed_grid.any_near(p, [&](std::uint32_t k) {
            return squared_norm(failed[k] - p) <
                   kFocusReach * kFocusReach * failed_radius[k] * failed_radius[k];
          });
      if (!near_failed) continue;
    }
    // Not next to a snapped vertex: a triangle with two of them could not be repaired later.
    auto eligible = [&](Index v) {
      if (!free[v] || snapped[v]) return false;
      bool lonely = true;
      m.for_each_outgoing(v, [&](Index hh) { lonely = lonely && !snapped[m.to_vertex(hh)]; });
      return lonely;
    };
    nearby_vertices(e, c.face, p, eligible, near);
    const SurfacePoint target = r.vertex_point(i);
    // At a sharp tip the faces around p disagree; its angle-weighted normal stands for them all.
    const Vec3 n_target = r.vertex_normals.empty() ? r.face_normals[target.face] : r.vertex_normals[i];
    Index best = kInvalidIndex;
    for (std::size_t k = 0; k < near.size() && k < kMaxTries; ++k) {
      const Index v = near[k];
      ring.clear();
      ring_positions.clear();
      m.for_each_outgoing(v, [&](Index hh) {
        ring.push_back(m.to_vertex(hh));
        ring_positions.push_back(e.positions[m.to_vertex(hh)]);
      });
      const std::size_t n = ring.size();
      const Vec3 x = e.positions[v];
      const Vec3 n_x = r.face_normals[e.refs[v].face];
      // No triangle of the fan may turn over, nor stop agreeing with R's normals if it did
      // before (the relaxation's fold guard) unless it turns by less than 60° (at sharp tips
      // the normals of R around disagree among themselves), nor get an angle below the floor.
      bool ok = n >= 3;
      for (std::size_t j = 0; j < n && ok; ++j) {
        const std::size_t jn = j + 1 < n ? j + 1 : 0;
        const Vec3& a = ring_positions[j];
        const Vec3& b = ring_positions[jn];
        const Vec3 ring_normals =
            r.face_normals[e.refs[ring[j]].face] + r.face_normals[e.refs[ring[jn]].face];
        const Vec3 n_new = cross(a - p, b - p), n_old = cross(a - x, b - x);
        const double turn = dot(n_new, n_old);
        ok = min_angle_sin2(p, a, b) >= floor_sin2 && turn > 0.0 &&
             (agrees_with_reference(p, a, b, n_target + ring_normals) ||
              !agrees_with_reference(x, a, b, n_x + ring_normals) ||
              turn * turn > kMaxTurnCos2 * squared_norm(n_new) * squared_norm(n_old));
      }
      if (!ok) continue;
      ++stats.tries;
      // Every vertex of R around that the move takes farther from the mesh must stay within
      // `gain` times the distance of p.
      const double after = probe.worst_increase(e, v, p, target.face);
      const double before = c.distance * c.distance;
      if (!(after < gain * gain * before)) continue;
      const SurfacePoint old_ref = e.refs[v];
      e.refs[v] = target;
      e.positions[v] = r.point(target);
      if (settle && !settle(v, old_ref, x)) {
        ++stats.undone;
        continue;
      }
      best = v;
      break;
    }
    if (best == kInvalidIndex) {
      if (failed.empty()) failed_distance = c.distance;
      failed_grid.insert(p, kFocusReach * c.h, static_cast<std::uint32_t>(failed.size()));
      failed.push_back(p);
      stats.failed.push_back({i, c.face});
      failed_radius.push_back(c.h);
      continue;
    }
    snapped[best] = 1;
    moved_grid.insert(p, c.h, static_cast<std::uint32_t>(moved_to.size()));
    moved_to.push_back(p);
    moved_radius.push_back(c.h);
    ++stats.snapped;
  }
  return stats;
}

}  // namespace isoremesh::relaxation
