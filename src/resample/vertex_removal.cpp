// Vertex deletion with 3D hole re-triangulation by recursive loop splitting [SZL92], with the
// topology guard of the paper (§4.4): a split is refused when its edge already exists in E.
#include "resample/vertex_removal.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace isoremesh {

namespace {

struct LoopSplitter {
  const HalfedgeMesh& mesh;
  const std::vector<Vec3>& positions;
  Vec3 normal;
  std::vector<Triangle> triangles;

  // Splits loop (CCW polygon of vertex ids). forced_i/forced_j: the only allowed first split.
  bool split(const std::vector<Index>& loop, int forced_i = -1, int forced_j = -1) {
    const int n = static_cast<int>(loop.size());
    if (n < 3) return n == 2;
    if (n == 3) {
      triangles.push_back({loop[0], loop[1], loop[2]});
      return true;
    }
    double best_quality = -1.0;
    int best_i = -1, best_j = -1;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // adjacent around the loop
        if (forced_i >= 0 && !(i == std::min(forced_i, forced_j) && j == std::max(forced_i, forced_j))) continue;
        const double q = split_quality(loop, i, j);
        if (q > best_quality) {
          best_quality = q;
          best_i = i;
          best_j = j;
        }
      }
    }
    if (best_i < 0) return false;
    std::vector<Index> first(loop.begin() + best_i, loop.begin() + best_j + 1);
    std::vector<Index> second(loop.begin() + best_j, loop.end());
    second.insert(second.end(), loop.begin(), loop.begin() + best_i + 1);
    return split(first) && split(second);
  }

  // [A]'s criterion: (min distance of the loop vertices to the split plane)^2 / |split|^2, or
  // -1 if the split is invalid (existing edge, or the two chains not strictly separated).
  double split_quality(const std::vector<Index>& loop, int i, int j) const {
    const Index a = loop[static_cast<std::size_t>(i)];
    const Index b = loop[static_cast<std::size_t>(j)];
    if (mesh.find_halfedge(a, b) != HalfedgeMesh::kInvalid) return -1.0;
    const Vec3& xa = positions[a];
    const Vec3 dir = positions[b] - xa;
    const double length2 = squared_norm(dir);
    const Vec3 m = normalized(cross(dir, normal));
    if (length2 <= 0.0 || squared_norm(m) == 0.0) return -1.0;
    const int n = static_cast<int>(loop.size());
    double min_distance = std::numeric_limits<double>::max();
    // Chain i -> j (exclusive) must lie strictly on one side, chain j -> i on the other.
    // For a counter-clockwise loop (seen along the normal) the chain i -> j lies on the side of
    // +m, the chain j -> i on the side of -m.
    for (int k = i + 1; k < j; ++k) {
      const double s = dot(positions[loop[static_cast<std::size_t>(k)]] - xa, m);
      if (!(s > 0.0)) return -1.0;
      min_distance = std::min(min_distance, s);
    }
    for (int k = j + 1; k < i + n; ++k) {
      const double s = dot(positions[loop[static_cast<std::size_t>(k % n)]] - xa, m);
      if (!(s < 0.0)) return -1.0;
      min_distance = std::min(min_distance, -s);
    }
    return min_distance * min_distance / length2;
  }
};

// Minimum over the triangles of the sine of their smallest angle, or -1 if a triangle turns
// against the normal or is degenerate.
double fan_quality(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles, const Vec3& normal) {
  double quality = 1.0;
  for (const Triangle& t : triangles) {
    const Vec3& a = positions[t[0]];
    const Vec3& b = positions[t[1]];
    const Vec3& c = positions[t[2]];
    const Vec3 n = cross(b - a, c - a);
    if (!(dot(n, normal) > 0.0)) return -1.0;
    const double area2 = norm(n);
    const double longest = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
    quality = std::min(quality, area2 / longest);
  }
  return quality;
}

bool fan_fallback(const HalfedgeMesh& mesh, const std::vector<Vec3>& positions, const std::vector<Index>& loop,
                  const Vec3& normal, std::vector<Triangle>* out) {
  const std::size_t n = loop.size();
  double best = -1.0;
  std::vector<Triangle> fan;
  for (std::size_t w = 0; w < n; ++w) {
    bool new_edges = true;
    for (std::size_t k = 2; k + 1 < n && new_edges; ++k)
      new_edges = mesh.find_halfedge(loop[w], loop[(w + k) % n]) == HalfedgeMesh::kInvalid;
    if (!new_edges) continue;
    fan.clear();
    for (std::size_t k = 1; k + 1 < n; ++k) fan.push_back({loop[w], loop[(w + k) % n], loop[(w + k + 1) % n]});
    const double q = fan_quality(positions, fan, normal);
    if (q > best) {
      best = q;
      *out = fan;
    }
  }
  return best > 0.0;
}

Vec3 star_normal(const EvolvingMesh& e, Index v) {
  Vec3 n;
  e.mesh.for_each_outgoing(v, [&](Index h) {
    if (e.mesh.is_boundary_halfedge(h)) return;
    const auto t = e.mesh.face_vertices(e.mesh.face(h));
    n += cross(e.positions[t[1]] - e.positions[t[0]], e.positions[t[2]] - e.positions[t[0]]);
  });
  return normalized(n);
}

// The reference vertex an old vertex stands on (its identity ref has one coordinate 1).
Index reference_vertex(const ReferenceMesh& r, const SurfacePoint& p) {
  for (std::size_t i = 0; i < 3; ++i)
    if (p.bary[i] == 1.0) return r.faces[p.face][i];
  return kInvalidIndex;
}

}  // namespace

bool remove_vertex(EvolvingMesh& e, Index v, const Vec3& normal) {
  HalfedgeMesh& m = e.mesh;
  if (m.is_deleted_vertex(v) || m.is_isolated(v)) return false;
  const bool boundary = m.is_boundary_vertex(v);
  const std::vector<Index> loop = m.link(v);
  const std::size_t faces = boundary ? loop.size() - 1 : loop.size();
  if (faces < (boundary ? 2U : 3U)) return false;

  // Feature neighbours: a vertex inside a feature chain needs the forced split along it.
  std::vector<int> feature_positions;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const Index h = m.find_halfedge(v, loop[k]);
    if (m.is_feature_edge(h) && !(boundary && (k == 0 || k + 1 == loop.size()))) feature_positions.push_back(static_cast<int>(k));
  }
  const int boundary_features = boundary ? (m.is_feature_edge(m.halfedge(v)) ? 1 : 0) +
                                               (m.is_feature_edge(m.find_halfedge(v, loop.front())) ? 1 : 0)
                                         : 0;
  const std::size_t phi = feature_positions.size() + static_cast<std::size_t>(boundary_features);
  if (boundary && !feature_positions.empty()) return false;  // a crease ends on the boundary: corner
  if (!boundary && phi != 0 && phi != 2) return false;       // a corner of the skeleton

  LoopSplitter splitter{m, e.positions, squared_norm(normal) > 0.0 ? normal : star_normal(e, v), {}};
  if (squared_norm(splitter.normal) == 0.0) return false;
  splitter.triangles.reserve(loop.size());
  bool ok;
  if (!boundary && phi == 2) {
    ok = splitter.split(loop, feature_positions[0], feature_positions[1]);
  } else {
    ok = splitter.split(loop);  // for a boundary vertex the chain's closing edge is the forced split
  }
  if (!ok && !boundary && phi == 0) {
    // Fallback (ALGORITHM.md §8.4 [R]): the fan from one link vertex w, i.e. the half-edge
    // collapse of v onto w, where its new edges are new to the mesh and no face turns over.
    ok = fan_fallback(m, e.positions, loop, splitter.normal, &splitter.triangles);
  }
  if (!ok) return false;
  Index feature_a = kInvalidIndex, feature_b = kInvalidIndex;
  if (!boundary && phi == 2) {
    feature_a = loop[static_cast<std::size_t>(feature_positions[0])];
    feature_b = loop[static_cast<std::size_t>(feature_positions[1])];
  } else if (boundary && boundary_features > 0) {
    feature_a = loop.back();
    feature_b = loop.front();
  }
  if (!m.replace_star(v, splitter.triangles)) return false;
  if (feature_a != kInvalidIndex) m.set_feature_edge(m.find_halfedge(feature_a, feature_b), true);
  e.refs[v].face = kInvalidIndex;
  return true;
}

RemovalStats remove_old_vertices(EvolvingMesh& e, const ReferenceMesh& reference) {
  RemovalStats stats;
  std::vector<Index> failed;
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    if (!e.has(v, kVertexOld) || e.has(v, kVertexKeep)) continue;
    if (remove_vertex(e, v)) {
      ++stats.removed;
    } else {
      failed.push_back(v);
    }
  }
  for (Index v : failed) {
    const Index rv = reference_vertex(reference, e.refs[v]);
    const Vec3 n = rv != kInvalidIndex && !reference.vertex_normals.empty() ? reference.vertex_normals[rv] : Vec3{};
    if (remove_vertex(e, v) || (squared_norm(n) > 0.0 && remove_vertex(e, v, n))) {
      ++stats.removed;
    } else {
      ++stats.kept;
      e.flags[v] = static_cast<std::uint8_t>(e.flags[v] & ~kVertexOld);
    }
  }
  return stats;
}

std::size_t enforce_budget(EvolvingMesh& e, std::size_t budget, Rng& rng) {
  std::size_t removed = 0;
  std::size_t count = e.mesh.num_vertices();
  if (count <= budget) return 0;
  std::vector<Index> candidates;
  for (Index v = 0; v < e.mesh.vertices_size(); ++v)
    if (!e.mesh.is_deleted_vertex(v) && !e.mesh.is_isolated(v) && e.flags[v] == 0 && !e.mesh.is_boundary_vertex(v))
      candidates.push_back(v);
  std::size_t attempts = 50 * (count - budget) + 100;
  while (count > budget && !candidates.empty() && attempts-- > 0) {
    const std::size_t k = rng.below(candidates.size());
    const Index v = candidates[k];
    candidates[k] = candidates.back();
    candidates.pop_back();
    if (remove_vertex(e, v)) {
      --count;
      ++removed;
    }
  }
  return removed;
}

}  // namespace isoremesh
