// Gap repair: see gap_repair.h.
#include "relax/gap_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "isoremesh/metrics.h"
#include "relax/error_pins.h"
#include "relax/region_walk.h"
#include "relax/triangle_guards.h"

namespace isoremesh::relaxation {

namespace {

constexpr std::size_t kChunk = 1024;
constexpr int kMaxDescentSteps = 256;
constexpr std::size_t kMaxBallFaces = 4096;  // bounds the ball search of SurfaceDescent
constexpr double kMaxWeightGain = 3.0;

// The barycentric coordinates of q (a point of the triangle's plane) in (a, b, c).
std::array<double, 3> barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1);
  const double d20 = dot(v2, v0), d21 = dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0.0)) return {1.0, 0.0, 0.0};
  double v = (d11 * d20 - d01 * d21) / den;
  double w = (d00 * d21 - d01 * d20) / den;
  v = std::clamp(v, 0.0, 1.0);
  w = std::clamp(w, 0.0, 1.0 - v);
  return {1.0 - v - w, v, w};
}

}  // namespace

SurfaceDescent::SurfaceDescent(const ReferenceMesh& r) : r_(r), stamp_(r.num_faces(), 0) {}

SurfaceDescent::Result SurfaceDescent::nearest(const Vec3& p, Index start, double enough2) {
  if (++visit_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    visit_ = 1;
  }
  auto closest = [&](Index f) {
    const Triangle& t = r_.faces[f];
    return closest_point_on_triangle(p, r_.positions[t[0]], r_.positions[t[1]], r_.positions[t[2]]);
  };
  Index f = start;
  stamp_[f] = visit_;
  Vec3 q = closest(f);
  double d2 = squared_norm(q - p);
  for (int step = 0; step < kMaxDescentSteps && d2 > enough2; ++step) {
    Index best = kInvalidIndex;
    double best_d2 = d2;
    Vec3 best_q;
    for (int j = 0; j < 3; ++j) {
      const Index across = r_.across[face_edge(f, j)];
      if (across == kInvalidIndex) continue;
      const Index g = face_of(across);
      if (stamp_[g] == visit_) continue;
      const Vec3 qg = closest(g);
      const double dg = squared_norm(qg - p);
      if (dg < best_d2) {
        best = g;
        best_d2 = dg;
        best_q = qg;
      }
    }
    if (best == kInvalidIndex) break;
    stamp_[best] = visit_;
    f = best;
    q = best_q;
    d2 = best_d2;
  }
  // The descent stops at a local minimum (noisy or sliver-ridden R): every face that meets the
  // ball around p through the current nearest point, reached over edges from it, is tested.
  if (++visit_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    visit_ = 1;
  }
  queue_.clear();
  queue_.push_back(f);
  stamp_[f] = visit_;
  for (std::size_t k = 0; k < queue_.size() && queue_.size() < kMaxBallFaces && d2 > enough2; ++k) {
    const Index g0 = queue_[k];
    for (int j = 0; j < 3; ++j) {
      const Index across = r_.across[face_edge(g0, j)];
      if (across == kInvalidIndex) continue;
      const Index g = face_of(across);
      if (stamp_[g] == visit_) continue;
      stamp_[g] = visit_;
      const Vec3 qg = closest(g);
      const double dg = squared_norm(qg - p);
      if (dg > d2) continue;
      queue_.push_back(g);
      if (dg < d2 || (dg == d2 && g < f)) {
        f = g;
        q = qg;
        d2 = dg;
      }
    }
  }
  const Triangle& t = r_.faces[f];
  Result result;
  result.point.face = f;
  result.point.bary = barycentric(q, r_.positions[t[0]], r_.positions[t[1]], r_.positions[t[2]]);
  result.position = r_.point(result.point);
  result.distance2 = squared_norm(result.position - p);
  // The evaluated point may differ from q by rounding; report the distance to q if smaller.
  result.distance2 = std::min(result.distance2, d2);
  return result;
}

namespace {

// A triangle given by its vertices' surface points and positions.
struct Tri {
  std::array<Vec3, 3> x;
  std::array<Index, 3> face;  // surface-point faces of the corners (descent starts)
};

// The farthest of a triangle's samples (centroid and edge midpoints) from R.
struct Far {
  double distance2 = 0.0;
  Vec3 sample;
  Vec3 nearest;
  std::array<double, 3> weight{};  // the sample's barycentric weights in the triangle
};

// With `enough2`, a sample within sqrt(enough2) of R counts as near (its distance is then an
// upper bound); the search from the other corners' faces runs only for samples still far.
Far farthest_sample(SurfaceDescent& descent, const Tri& t, double enough2 = -1.0) {
  Far far;
  far.distance2 = -1.0;
  // From the faces of the corners the sample depends on (the nearest point found from one of
  // them can be a local minimum where R folds).
  auto test = [&](const std::array<double, 3>& w) {
    const Vec3 s = w[0] * t.x[0] + w[1] * t.x[1] + w[2] * t.x[2];
    SurfaceDescent::Result hit;
    hit.distance2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < 3 && hit.distance2 > enough2; ++k) {
      bool seen = false;
      for (std::size_t j = 0; j < k; ++j) seen = seen || (w[j] > 0.0 && t.face[j] == t.face[k]);
      if (!(w[k] > 0.0) || seen) continue;
      const SurfaceDescent::Result h = descent.nearest(s, t.face[k], enough2);
      if (h.distance2 < hit.distance2) hit = h;
    }
    if (hit.distance2 > far.distance2) {
      far.distance2 = hit.distance2;
      far.sample = s;
      far.nearest = hit.position;
      far.weight = w;
    }
  };
  constexpr double third = 1.0 / 3.0;
  test({third, third, third});
  test({0.5, 0.5, 0.0});
  test({0.0, 0.5, 0.5});
  test({0.5, 0.0, 0.5});
  return far;
}

// The squared distance from R of the sample with weights w in t (from the faces of the corners
// it depends on, until one finds it within sqrt(enough2)).
double far_of_sample(SurfaceDescent& descent, const Tri& t, const std::array<double, 3>& w, double enough2) {
  const Vec3 s = w[0] * t.x[0] + w[1] * t.x[1] + w[2] * t.x[2];
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < 3 && best > enough2; ++k) {
    bool seen = false;
    for (std::size_t j = 0; j < k; ++j) seen = seen || (w[j] > 0.0 && t.face[j] == t.face[k]);
    if (!(w[k] > 0.0) || seen) continue;
    best = std::min(best, descent.nearest(s, t.face[k], enough2).distance2);
  }
  return best;
}

double mean_edge(const Tri& t) {
  return (norm(t.x[1] - t.x[0]) + norm(t.x[2] - t.x[1]) + norm(t.x[0] - t.x[2])) / 3.0;
}

Tri triangle_of(const EvolvingMesh& e, Index a, Index b, Index c) {
  return Tri{{e.positions[a], e.positions[b], e.positions[c]},
             {e.refs[a].face, e.refs[b].face, e.refs[c].face}};
}

// Vertices of R near a change and their distances to the triangles before and after it.
class FlipProbe {
 public:
  explicit FlipProbe(const ReferenceMesh& r) : r_(r), walk_(r) {}

  // The largest squared distance from the vertices of R within `radius` of `centre` (found by a
  // walk over R from `starts`) to the mesh after the change, among those it takes farther away:
  // `before` and `after` are the changed triangles, `rest` the unchanged ones around them.
  double worst_increase(const std::vector<Index>& starts, const Vec3& centre, double radius,
                        const std::vector<Tri>& before, const std::vector<Tri>& after,
                        const std::vector<Tri>& rest) {
    const double r2 = radius * radius;
    const std::vector<Index>& region =
        walk_.gather(starts, [&](const Vec3& q) { return squared_norm(q - centre) <= r2; });
    auto min_distance2 = [](const Vec3& z, const std::vector<Tri>& tris, double stop) {
      double d = std::numeric_limits<double>::infinity();
      for (const Tri& t : tris) {
        d = std::min(d, squared_norm(closest_point_on_triangle(z, t.x[0], t.x[1], t.x[2]) - z));
        if (d <= stop) break;
      }
      return d;
    };
    double worst = 0.0;
    for (const Index q : region) {
      const Vec3& z = r_.positions[q];
      const double d_old = min_distance2(z, before, 0.0);
      const double d_new = min_distance2(z, after, 0.0);
      if (!(d_new > d_old) || !(d_new > worst)) continue;
      const double d_rest = min_distance2(z, rest, d_old);
      if (d_rest > d_old) worst = std::max(worst, std::min(d_new, d_rest));
    }
    return worst;
  }

 private:
  const ReferenceMesh& r_;
  RegionWalk walk_;
};

struct Candidate {
  double distance = 0.0;
  Index face = kInvalidIndex;
};

}  // namespace

GapStats repair_gaps(EvolvingMesh& e, const ReferenceMesh& r, const std::vector<std::uint8_t>& free,
                     const std::vector<std::uint8_t>& locked, double ratio, std::size_t max_repairs,
                     double min_angle_deg, double gain, double nudge_below_deg,
                     const std::vector<std::array<Index, 2>>& far_input, WorkerPool& pool, MeshBvh* index) {
  GapStats stats;
  HalfedgeMesh& m = e.mesh;
  const Index nf = m.faces_size();
  // Screen, in fixed chunks: the distance of every triangle's centroid and (once per edge, by
  // the half-edge of the pair with the lower index) of every edge midpoint; a sample within the
  // limit of its triangles counts as near without its exact distance.
  std::vector<double> far_distance(nf, 0.0);
  std::vector<double> limit(nf, 0.0);
  std::vector<double> edge_distance(m.halfedges_size(), 0.0);
  std::vector<SurfaceDescent> descents;
  descents.reserve(static_cast<std::size_t>(pool.size()));
  for (int k = 0; k < pool.size(); ++k) descents.emplace_back(r);
  const std::size_t chunks = (nf + kChunk - 1) / kChunk;
  pool.run(chunks, [&](std::size_t c, int) {
    const Index end = static_cast<Index>(std::min<std::size_t>(nf, (c + 1) * kChunk));
    for (auto f = static_cast<Index>(c * kChunk); f < end; ++f) {
      if (m.is_deleted_face(f)) continue;
      const auto v = m.face_vertices(f);
      limit[f] = ratio * mean_edge(triangle_of(e, v[0], v[1], v[2]));
    }
  });
  pool.run(chunks, [&](std::size_t c, int thread) {
    SurfaceDescent& descent = descents[static_cast<std::size_t>(thread)];
    const Index end = static_cast<Index>(std::min<std::size_t>(nf, (c + 1) * kChunk));
    for (auto f = static_cast<Index>(c * kChunk); f < end; ++f) {
      if (m.is_deleted_face(f)) continue;
      const Index h0 = m.face_halfedge(f);
      const Index h1 = m.next(h0), h2 = m.next(h1);
      const Tri t = triangle_of(e, m.from_vertex(h0), m.from_vertex(h1), m.from_vertex(h2));
      const double centroid =
          far_of_sample(descent, t, {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0}, limit[f] * limit[f]);
      far_distance[f] = centroid;
      std::size_t k = 0;
      for (const Index h : {h0, h1, h2}) {
        const Index o = HalfedgeMesh::opposite(h);
        const Index g = m.face(o);
        if (g == HalfedgeMesh::kInvalid || h < o) {
          const double lim = g == HalfedgeMesh::kInvalid ? limit[f] : std::min(limit[f], limit[g]);
          std::array<double, 3> w{0.0, 0.0, 0.0};
          w[k] = 0.5;
          w[(k + 1) % 3] = 0.5;
          edge_distance[h] = far_of_sample(descent, t, w, lim * lim);
        }
        ++k;
      }
    }
  });
  for (Index f = 0; f < nf; ++f) {
    if (m.is_deleted_face(f)) continue;
    const Index h0 = m.face_halfedge(f);
    double d2 = far_distance[f];
    for (Index h = h0, k = 0; k < 3; h = m.next(h), ++k) {
      const Index o = HalfedgeMesh::opposite(h);
      d2 = std::max(d2, edge_distance[m.face(o) == HalfedgeMesh::kInvalid || h < o ? h : o]);
    }
    const double d = std::sqrt(d2);
    far_distance[f] = d > limit[f] ? d : 0.0;
  }
  std::vector<Candidate> candidates;
  for (Index f = 0; f < nf; ++f)
    if (far_distance[f] > 0.0) candidates.push_back({far_distance[f], f});
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.distance > b.distance || (a.distance == b.distance && a.face < b.face);
  });
  stats.candidates = candidates.size();
  if (candidates.empty() && far_input.empty()) return stats;

  SurfaceDescent& descent = descents[0];
  FlipProbe flip_probe(r);
  ErrorProbe move_probe(r, &pool);
  const double floor_sin2 = std::pow(std::sin(min_angle_deg * std::numbers::pi / 180.0), 2);
  auto normal_sum = [&](const Tri& t) {
    return r.face_normals[t.face[0]] + r.face_normals[t.face[1]] + r.face_normals[t.face[2]];
  };
  auto acceptable = [&](const Tri& t) {
    return min_angle_sin2(t.x[0], t.x[1], t.x[2]) >= floor_sin2 &&
           agrees_with_reference(t.x[0], t.x[1], t.x[2], normal_sum(t));
  };
  // Samples within sqrt(near2) of R need no exact distance (the comparisons below are against
  // gain² times the candidate's squared distance, which exceeds near2); set per candidate.
  double near2 = 0.0;
  const bool nudge = nudge_below_deg > 0.0;
  const double rough_sin2 =
      std::pow(std::sin(std::max(min_angle_deg - nudge_below_deg, 0.0) * std::numbers::pi / 180.0), 2);
  auto roughly_acceptable = [&](const Tri& t) {
    return min_angle_sin2(t.x[0], t.x[1], t.x[2]) >= rough_sin2 &&
           agrees_with_reference(t.x[0], t.x[1], t.x[2], normal_sum(t));
  };
  auto worst_of = [&](const std::vector<Tri>& tris) {
    double worst = 0.0;
    for (const Tri& t : tris) worst = std::max(worst, farthest_sample(descent, t, near2).distance2);
    return worst;
  };
  std::vector<Tri> before, after, rest;
  std::vector<Index> ring, starts;
  std::size_t repairs_made = 0;
  std::vector<Index> rest_faces;
  // Whether flipping h (with `before` and `after` set to its two triangles before and after)
  // takes no vertex of R near the quad farther than allowed2 from the mesh.
  double allowed2 = 0.0;
  auto flip_keeps_input = [&](Index h) {
    const Index o = HalfedgeMesh::opposite(h);
    const Index f = m.face(h);
    const Index a = m.from_vertex(h), b = m.to_vertex(h), cc = m.to_vertex(m.next(h)),
                dd = m.to_vertex(m.next(o));
    rest.clear();
    rest_faces.clear();
    for (const Index u : {a, b, cc, dd})
      m.for_each_outgoing(u, [&](Index hh) {
        const Index g = m.face(hh);
        if (g != HalfedgeMesh::kInvalid && g != f && g != m.face(o)) rest_faces.push_back(g);
      });
    std::sort(rest_faces.begin(), rest_faces.end());
    rest_faces.erase(std::unique(rest_faces.begin(), rest_faces.end()), rest_faces.end());
    for (const Index g : rest_faces) {
      const auto gv = m.face_vertices(g);
      rest.push_back(triangle_of(e, gv[0], gv[1], gv[2]));
    }
    const Vec3 centre = 0.25 * (e.positions[a] + e.positions[b] + e.positions[cc] + e.positions[dd]);
    double radius = 0.0;
    for (const Index u : {a, b, cc, dd}) radius = std::max(radius, norm(e.positions[u] - centre));
    starts = {e.refs[a].face, e.refs[b].face, e.refs[cc].face, e.refs[dd].face};
    return flip_probe.worst_increase(starts, centre, radius, before, after, rest) < allowed2;
  };
  // Sets `before` and `after` to the two triangles of h's quad before and after flipping h;
  // false if h cannot be flipped (boundary, feature, or the flip would duplicate an edge).
  auto flip_quad = [&](Index h) {
    if (m.is_boundary_edge(h) || m.is_feature_edge(h) || !m.is_flip_ok(h)) return false;
    const Index o = HalfedgeMesh::opposite(h);
    const Index a = m.from_vertex(h), b = m.to_vertex(h), cc = m.to_vertex(m.next(h)),
                dd = m.to_vertex(m.next(o));
    before = {triangle_of(e, a, b, cc), triangle_of(e, b, a, dd)};
    after = {triangle_of(e, a, dd, cc), triangle_of(e, dd, b, cc)};
    return true;
  };
  // Sets `after` to `fan` (the triangles around a vertex, the vertex first) with the vertex moved
  // to `hit`; true if every triangle stays acceptable and keeps its orientation.
  auto move_fan = [&](const std::vector<Tri>& fan, const SurfaceDescent::Result& hit) {
    const Vec3& y = hit.position;
    after = fan;
    for (std::size_t j = 0; j < fan.size(); ++j) {
      after[j].x[0] = y;
      after[j].face[0] = hit.point.face;
      if (!acceptable(after[j]) || !(dot(cross(after[j].x[1] - y, after[j].x[2] - y),
                                         cross(fan[j].x[1] - fan[j].x[0], fan[j].x[2] - fan[j].x[0])) > 0.0))
        return false;
    }
    return true;
  };
  // The fan of v as triangles (v first); false if v has fewer than three neighbours.
  auto fan_of = [&](Index v, std::vector<Tri>& fan) {
    ring.clear();
    m.for_each_outgoing(v, [&](Index hh) { ring.push_back(m.to_vertex(hh)); });
    const std::size_t n = ring.size();
    if (n < 3) return false;
    fan.clear();
    for (std::size_t j = 0; j < n; ++j) fan.push_back(triangle_of(e, v, ring[j], ring[(j + 1) % n]));
    return true;
  };
  // Applies the chosen change (a flip of best_flip, or best_vertex moved to best_point).
  auto apply = [&](Index best_flip, Index best_vertex, const SurfacePoint& best_point, std::size_t& flips,
                   std::size_t& moves) {
    if (best_flip != HalfedgeMesh::kInvalid) {
      m.flip(best_flip);
      ++flips;
      ++repairs_made;
    } else if (best_vertex != kInvalidIndex) {
      e.refs[best_vertex] = best_point;
      e.positions[best_vertex] = r.point(best_point);
      ++moves;
      ++repairs_made;
    }
  };

  for (const Candidate& c : candidates) {
    if (repairs_made >= max_repairs) break;
    const Index f = c.face;
    const auto fv = m.face_vertices(f);
    const Tri t = triangle_of(e, fv[0], fv[1], fv[2]);
    const Far far = farthest_sample(descent, t);
    const double d2 = far.distance2;
    const double d = std::sqrt(d2);
    if (!(d > ratio * mean_edge(t))) continue;  // an earlier repair covered it
    allowed2 = gain * gain * d2;                // the probes' bound for other vertices of R
    near2 = 0.25 * gain * gain * ratio * ratio * mean_edge(t) * mean_edge(t);

    // The best change found so far: its largest squared sample distance, and how to apply it.
    double best = allowed2;
    Index best_flip = HalfedgeMesh::kInvalid;
    Index best_vertex = kInvalidIndex;
    SurfacePoint best_point;

    // Flips of the triangle's edges.
    const Index h0 = m.face_halfedge(f);
    for (Index h = h0, k = 0; k < 3; h = m.next(h), ++k) {
      if (!flip_quad(h) || !acceptable(after[0]) || !acceptable(after[1])) continue;
      // `before` holds the candidate, so its largest squared distance is at least d2 and
      // new_worst < best <= gain² d2 implies the gain over it.
      const double new_worst = worst_of(after);
      if (!(new_worst < best)) continue;
      if (!flip_keeps_input(h)) continue;
      best = new_worst;
      best_flip = h;
      best_vertex = kInvalidIndex;
    }

    // Moves of the triangle's vertices towards R.
    const Vec3 offset = far.nearest - far.sample;
    for (std::size_t k = 0; k < 3; ++k) {
      const Index v = fv[k];
      if (!free[v] || locked[v] || !(far.weight[k] > 0.0)) continue;
      if (m.is_boundary_vertex(v) || !fan_of(v, before)) continue;
      for (const double scale : {1.0, std::min(1.0 / far.weight[k], kMaxWeightGain)}) {
        const SurfaceDescent::Result hit = descent.nearest(e.positions[v] + scale * offset, e.refs[v].face);
        if (!move_fan(before, hit)) continue;
        const double new_worst = worst_of(after);  // the fan holds the candidate (see the flips)
        if (!(new_worst < best)) continue;
        if (!(move_probe.worst_increase(e, v, hit.position, hit.point.face) < allowed2)) continue;
        best = new_worst;
        best_flip = HalfedgeMesh::kInvalid;
        best_vertex = v;
        best_point = hit.point;
      }
    }

    // A flip that would leave an angle a little below the floor, with one vertex of the quad
    // then moved towards the centroid of its ring to lift the angles above it.
    // The edges of the candidate as directed half-edges, taken before any trial flip (a flip and
    // its undo keep every other half-edge of the quad's boundary, but may renumber the faces).
    bool nudged = false;
    const std::array<Index, 3> edges{h0, m.next(h0), m.next(m.next(h0))};
    for (std::size_t k = 0;
         k < 3 && nudge && best_flip == HalfedgeMesh::kInvalid && best_vertex == kInvalidIndex && !nudged;
         ++k) {
      const Index h = edges[k];
      if (!flip_quad(h)) continue;
      const Index a = m.from_vertex(h), b = m.to_vertex(h), cc = m.to_vertex(m.next(h)),
                  dd = m.to_vertex(m.next(HalfedgeMesh::opposite(h)));
      if (acceptable(after[0]) && acceptable(after[1])) continue;  // tried above
      if (!roughly_acceptable(after[0]) || !roughly_acceptable(after[1])) continue;
      const double new_worst = worst_of(after);  // `before` holds the candidate (see above)
      if (!(new_worst < allowed2) || !flip_keeps_input(h)) continue;
      m.flip(h);  // now h joins cc and dd
      const Index pair[2] = {m.face(h), m.face(HalfedgeMesh::opposite(h))};
      for (const Index q : {a, b, cc, dd}) {
        if (nudged || !free[q] || locked[q] || m.is_boundary_vertex(q)) continue;
        std::vector<Tri>& fan = rest;
        if (!fan_of(q, fan)) continue;
        Vec3 centroid{0.0, 0.0, 0.0};
        for (const Index u : ring) centroid = centroid + e.positions[u];
        centroid = centroid / static_cast<double>(ring.size());
        for (const double share : {0.5, 1.0}) {
          const SurfaceDescent::Result hit =
              descent.nearest(e.positions[q] + share * (centroid - e.positions[q]), e.refs[q].face);
          bool ok = move_fan(fan, hit);
          // The pair's triangle without q must pass the floor as it is.
          for (const Index g : pair) {
            const auto gv = m.face_vertices(g);
            if (ok && gv[0] != q && gv[1] != q && gv[2] != q)
              ok = acceptable(triangle_of(e, gv[0], gv[1], gv[2]));
          }
          if (!ok) continue;
          double worst = worst_of(after);
          for (const Index g : pair) {
            const auto gv = m.face_vertices(g);
            if (gv[0] != q && gv[1] != q && gv[2] != q)
              worst = std::max(worst, worst_of({triangle_of(e, gv[0], gv[1], gv[2])}));
          }
          if (!(worst < allowed2) ||
              !(move_probe.worst_increase(e, q, hit.position, hit.point.face) < allowed2))
            continue;
          e.refs[q] = hit.point;
          e.positions[q] = r.point(hit.point);
          nudged = true;
          break;
        }
      }
      if (nudged) {
        ++stats.flips;
        ++stats.moves;
        ++repairs_made;
      } else {
        m.flip(h);  // back to the edge of a and b
      }
    }
    if (nudged) continue;
    apply(best_flip, best_vertex, best_point, stats.flips, stats.moves);
  }

  // Vertices of R the snap left far from the mesh: the same flips and moves, judged by the
  // distance of that vertex from the triangles around its nearest face.
  std::vector<Index> local, fan_faces;
  // Besides the snap's failures, the centroids of R's faces longer than the mesh's mean edge
  // that lie far from it: their interior can be far although their corners are near. None on
  // inputs finer than the mesh (no BVH is built then).
  struct FarPoint {
    double distance = 0.0;
    Vec3 point;
    Index face = kInvalidIndex;
  };
  std::vector<FarPoint> far_points;
  for (const auto& [i, f] : far_input) far_points.push_back({0.0, r.positions[i], f});
  {
    double sum = 0.0;
    std::size_t count = 0;
    for (Index f = 0; f < nf; ++f) {
      if (m.is_deleted_face(f)) continue;
      const auto v = m.face_vertices(f);
      sum += mean_edge(triangle_of(e, v[0], v[1], v[2]));
      ++count;
    }
    const double h2 =
        count > 0 ? (sum / static_cast<double>(count)) * (sum / static_cast<double>(count)) : 0.0;
    std::vector<Index> large;
    for (Index g = 0; g < r.num_faces(); ++g) {
      const Triangle& t = r.faces[g];
      const Vec3 &a = r.positions[t[0]], &b = r.positions[t[1]], &c = r.positions[t[2]];
      if (std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)}) <= h2) continue;
      if (r.feature[face_edge(g, 0)] || r.feature[face_edge(g, 1)] || r.feature[face_edge(g, 2)]) continue;
      large.push_back(g);
    }
    if (!large.empty()) {
      MeshBvh own_index;
      MeshBvh& mesh_index = index ? *index : own_index;
      mesh_index.update(e);
      const std::vector<Index>& face_of_triangle = mesh_index.face_of_triangle();
      const TriangleBvh& bvh = mesh_index.bvh();
      // In fixed chunks, each starting without a hint (R's faces come in a coherent order, so
      // the previous face's nearest triangle is a good start): the same for any thread count.
      std::vector<FarPoint> far_faces(large.size());
      pool.run((large.size() + kChunk - 1) / kChunk, [&](std::size_t c, int) {
        const std::size_t end = std::min(large.size(), (c + 1) * kChunk);
        Index hint = kInvalidIndex;
        for (std::size_t i = c * kChunk; i < end; ++i) {
          const Triangle& t = r.faces[large[i]];
          const Vec3 centroid = (r.positions[t[0]] + r.positions[t[1]] + r.positions[t[2]]) / 3.0;
          const TriangleBvh::Hit hit = bvh.closest(centroid, hint);
          hint = hit.face;
          const Index f = face_of_triangle[hit.face];
          const auto v = m.face_vertices(f);
          if (hit.distance > ratio * mean_edge(triangle_of(e, v[0], v[1], v[2])))
            far_faces[i] = {hit.distance, centroid, f};
        }
      });
      for (const FarPoint& far : far_faces)
        if (far.face != kInvalidIndex) far_points.push_back(far);
    }
  }
  std::stable_sort(far_points.begin(), far_points.end(),
                   [](const FarPoint& a, const FarPoint& b) { return a.distance > b.distance; });
  for (const FarPoint& candidate : far_points) {
    const Index f = candidate.face;
    if (repairs_made >= max_repairs) break;
    if (m.is_deleted_face(f)) continue;
    const Vec3& p = candidate.point;
    const auto fv = m.face_vertices(f);
    local.clear();
    for (const Index u : fv)
      m.for_each_outgoing(u, [&](Index hh) {
        if (m.face(hh) != HalfedgeMesh::kInvalid) local.push_back(m.face(hh));
      });
    std::sort(local.begin(), local.end());
    local.erase(std::unique(local.begin(), local.end()), local.end());
    // p's squared distance from the local triangles, with `skip` left out and `extra` added.
    auto distance2 = [&](const std::vector<Index>& skip, const std::vector<Tri>& extra) {
      double d = std::numeric_limits<double>::infinity();
      for (const Index g : local) {
        if (std::find(skip.begin(), skip.end(), g) != skip.end()) continue;
        const auto gv = m.face_vertices(g);
        d = std::min(d, squared_norm(closest_point_on_triangle(p, e.positions[gv[0]], e.positions[gv[1]],
                                                               e.positions[gv[2]]) -
                                     p));
      }
      for (const Tri& t : extra)
        d = std::min(d, squared_norm(closest_point_on_triangle(p, t.x[0], t.x[1], t.x[2]) - p));
      return d;
    };
    const double d2 = distance2({}, {});
    const Tri t = triangle_of(e, fv[0], fv[1], fv[2]);
    if (!(d2 > ratio * ratio * mean_edge(t) * mean_edge(t))) continue;
    allowed2 = gain * gain * d2;
    near2 = 0.25 * gain * gain * ratio * ratio * mean_edge(t) * mean_edge(t);
    double best = allowed2;
    Index best_flip = HalfedgeMesh::kInvalid;
    Index best_vertex = kInvalidIndex;
    SurfacePoint best_point;
    const Index h0 = m.face_halfedge(f);
    for (Index h = h0, k = 0; k < 3; h = m.next(h), ++k) {
      if (!flip_quad(h) || !acceptable(after[0]) || !acceptable(after[1])) continue;
      const double reach = distance2({f, m.face(HalfedgeMesh::opposite(h))}, after);
      if (!(reach < best) || !(worst_of(after) < allowed2) || !flip_keeps_input(h)) continue;
      best = reach;
      best_flip = h;
    }
    const Vec3 q = closest_point_on_triangle(p, t.x[0], t.x[1], t.x[2]);
    const std::array<double, 3> weight = barycentric(q, t.x[0], t.x[1], t.x[2]);
    const Vec3 offset = p - q;
    for (std::size_t k = 0; k < 3; ++k) {
      const Index v = fv[k];
      if (!free[v] || locked[v] || !(weight[k] > 0.0) || m.is_boundary_vertex(v)) continue;
      if (!fan_of(v, before)) continue;
      fan_faces.clear();
      m.for_each_outgoing(v, [&](Index hh) { fan_faces.push_back(m.face(hh)); });
      for (const double scale : {1.0, std::min(1.0 / weight[k], kMaxWeightGain)}) {
        const SurfaceDescent::Result hit = descent.nearest(e.positions[v] + scale * offset, e.refs[v].face);
        if (!move_fan(before, hit)) continue;
        const double reach = distance2(fan_faces, after);
        if (!(reach < best) || !(worst_of(after) < allowed2)) continue;
        if (!(move_probe.worst_increase(e, v, hit.position, hit.point.face) < allowed2)) continue;
        best = reach;
        best_flip = HalfedgeMesh::kInvalid;
        best_vertex = v;
        best_point = hit.point;
      }
    }
    apply(best_flip, best_vertex, best_point, stats.input_flips, stats.input_moves);
  }
  return stats;
}

}  // namespace isoremesh::relaxation
