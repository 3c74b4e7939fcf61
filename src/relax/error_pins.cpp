// Error pins: see error_pins.h.
#include "relax/error_pins.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "isoremesh/metrics.h"

namespace isoremesh::relaxation {

namespace {

constexpr std::size_t kChunk = 1024;
constexpr std::size_t kMaxTries = 6;  // nearest free vertices tried per candidate

// sin² of the smallest angle of the triangle (a, b, c); 0 for degenerate triangles.
double min_angle_sin2(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double lab = squared_norm(b - a), lbc = squared_norm(c - b), lca = squared_norm(a - c);
  const double longest = std::max({lab, lbc, lca});
  const double middle = lab + lbc + lca - longest - std::min({lab, lbc, lca});
  const double p = longest * middle;
  return p > 0.0 ? squared_norm(cross(b - a, c - a)) / p : 0.0;
}

}  // namespace

PinStats pin_far_points(EvolvingMesh& e, const ReferenceMesh& r, const std::vector<std::uint8_t>& free,
                        std::vector<Vec3>& tether, std::vector<double>& tether_r2, double ratio,
                        double tether_length, double min_angle_deg, WorkerPool& pool) {
  PinStats stats;
  const HalfedgeMesh& m = e.mesh;
  // The current mesh as triangles, with the half-edge face of each.
  TriangleMesh current;
  current.positions = e.positions;
  std::vector<Index> face_of_triangle;
  for (Index f = 0; f < m.faces_size(); ++f) {
    if (m.is_deleted_face(f)) continue;
    const auto t = m.face_vertices(f);
    current.faces.push_back({t[0], t[1], t[2]});
    face_of_triangle.push_back(f);
  }
  if (current.faces.empty()) return stats;
  const TriangleBvh bvh(current, pool.size());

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
  std::vector<std::pair<double, Index>> candidates;
  for (Index i = 0; i < nr; ++i)
    if (nearest[i] != kInvalidIndex && !on_feature[i]) candidates.push_back({distance[i], i});
  stats.candidates = candidates.size();
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });

  const double floor_sin2 = std::pow(std::sin(min_angle_deg * std::numbers::pi / 180.0), 2);
  std::vector<Vec3> pins;  // positions pinned in this pass
  std::vector<double> pin_radius;
  std::vector<Index> near;
  std::vector<Vec3> ring;
  std::vector<Index> ring_vertices;
  for (const auto& [dist, i] : candidates) {
    const Vec3& p = r.positions[i];
    const Triangle& t = current.faces[nearest[i]];
    const double h = mean_edge(t);
    bool covered = false;
    for (std::size_t k = 0; k < pins.size() && !covered; ++k) covered = norm(pins[k] - p) < pin_radius[k];
    if (covered) continue;
    // Free vertices of the nearest triangle and their neighbours, nearest first.
    near.clear();
    for (Index v : t) {
      near.push_back(v);
      m.for_each_outgoing(v, [&](Index hh) { near.push_back(m.to_vertex(hh)); });
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    near.erase(
        std::remove_if(near.begin(), near.end(), [&](Index v) { return !free[v] || tether_r2[v] >= 0.0; }),
        near.end());
    std::sort(near.begin(), near.end(), [&](Index a, Index b) {
      const double da = squared_norm(e.positions[a] - p), db = squared_norm(e.positions[b] - p);
      return da < db || (da == db && a < b);
    });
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
    pins.push_back(p);
    pin_radius.push_back(h);
    ++stats.pinned;
  }
  return stats;
}

}  // namespace isoremesh::relaxation
