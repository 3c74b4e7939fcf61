// Vertex deletion with 3D hole re-triangulation by recursive loop splitting [SZL92], with the
// topology guard of the paper (§4.4): a split is refused when its edge already exists in E.
#include "resample/vertex_removal.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

namespace isoremesh {

namespace {

struct LoopSplitter {
  const HalfedgeMesh& mesh;
  const std::vector<Vec3>& positions;
  Vec3 normal;
  std::vector<Triangle>& triangles;         // the result (cleared by the caller)
  std::deque<std::vector<Index>>& buffers;  // split_at's sub-loops, two per recursion depth
  std::vector<Vec3>& points;                // the positions of the loop being split

  // Splits a loop (counter-clockwise polygon of vertex ids) recursively at the best valid split
  // line; a loop without one is fanned from its best vertex instead, if that is valid.
  bool split(const std::vector<Index>& loop, std::size_t depth = 0) {
    const int n = static_cast<int>(loop.size());
    if (n < 3) return n == 2;
    if (n == 3) {
      triangles.push_back({loop[0], loop[1], loop[2]});
      return true;
    }
    // The loop's positions, contiguous for the O(n³) search below (the recursion refills them
    // only after this level's search is done).
    points.resize(loop.size());
    for (std::size_t k = 0; k < loop.size(); ++k) points[k] = positions[loop[k]];
    double best_quality = -1.0;
    int best_i = -1, best_j = -1;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // adjacent around the loop
        // Only a split that beats the best so far needs the (costlier) check that its edge is
        // new: the same split wins as if every candidate had been checked.
        const double q = split_quality(loop, i, j, best_quality);
        if (q > best_quality &&
            mesh.find_halfedge(loop[static_cast<std::size_t>(i)], loop[static_cast<std::size_t>(j)]) ==
                HalfedgeMesh::kInvalid) {
          best_quality = q;
          best_i = i;
          best_j = j;
        }
      }
    }
    if (best_i < 0) return fan(loop);
    return split_at(loop, best_i, best_j, normal, normal, depth);
  }

  // Splits at (i, j) and triangulates each side with its own plane normal.
  bool split_at(const std::vector<Index>& loop, int i, int j, const Vec3& first_normal,
                const Vec3& second_normal, std::size_t depth = 0) {
    // The two sub-loops of each recursion depth live in buffers reused from hole to hole.
    if (buffers.size() < 2 * (depth + 1)) buffers.resize(2 * (depth + 1));
    std::vector<Index>& first = buffers[2 * depth];
    std::vector<Index>& second = buffers[2 * depth + 1];
    first.assign(loop.begin() + i, loop.begin() + j + 1);
    second.assign(loop.begin() + j, loop.end());
    second.insert(second.end(), loop.begin(), loop.begin() + i + 1);
    const Vec3 saved = normal;
    normal = first_normal;
    const bool ok_first = split(first, depth + 1);
    normal = second_normal;
    const bool ok_second = ok_first && split(second, depth + 1);
    normal = saved;
    return ok_second;
  }

  // The fan from one loop vertex w (a half-edge collapse onto w), where all its diagonals are new
  // to the mesh and no triangle turns against the normal; the best-shaped such fan.
  bool fan(const std::vector<Index>& loop) {
    const std::size_t n = loop.size();
    double best = 0.0;
    std::size_t best_w = n;
    for (std::size_t w = 0; w < n; ++w) {
      bool new_edges = true;
      for (std::size_t k = 2; k + 1 < n && new_edges; ++k)
        new_edges = mesh.find_halfedge(loop[w], loop[(w + k) % n]) == HalfedgeMesh::kInvalid;
      if (!new_edges) continue;
      double quality = 1.0;
      for (std::size_t k = 1; k + 1 < n && quality > 0.0; ++k) {
        const Vec3& a = positions[loop[w]];
        const Vec3& b = positions[loop[(w + k) % n]];
        const Vec3& c = positions[loop[(w + k + 1) % n]];
        const Vec3 cr = cross(b - a, c - a);
        const double longest = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
        quality = dot(cr, normal) > 0.0 ? std::min(quality, norm(cr) / longest) : -1.0;
      }
      if (quality > best) {
        best = quality;
        best_w = w;
      }
    }
    if (best_w == n) return false;
    for (std::size_t k = 1; k + 1 < n; ++k)
      triangles.push_back({loop[best_w], loop[(best_w + k) % n], loop[(best_w + k + 1) % n]});
    return true;
  }

  // [A]'s criterion: (min distance of the loop vertices to the split plane)^2 / |split|^2, or
  // -1 if the two chains are not strictly separated by the split plane, or if the criterion
  // cannot exceed `beat`. Whether the split edge already exists is the caller's check.
  double split_quality(const std::vector<Index>& loop, int i, int j, double beat) const {
    // (points[k] = positions[loop[k]], filled by split.)
    const Vec3& xa = points[static_cast<std::size_t>(i)];
    const Vec3 dir = points[static_cast<std::size_t>(j)] - xa;
    const double length2 = squared_norm(dir);
    const Vec3 m = normalized(cross(dir, normal));
    if (length2 <= 0.0 || squared_norm(m) == 0.0) return -1.0;
    const int n = static_cast<int>(loop.size());
    // The running minimum only decreases: stop once its criterion is no better than `beat`.
    // (With a margin for the rounding of the division below, so that no split is cut off that
    // would have won.)
    const double floor2 = beat > 0.0 ? beat * length2 * (1.0 - 1e-12) : 0.0;
    double min_distance = std::numeric_limits<double>::max();
    // Chain i -> j (exclusive) must lie strictly on one side, chain j -> i on the other.
    // For a counter-clockwise loop (seen along the normal) the chain i -> j lies on the side of
    // +m, the chain j -> i on the side of -m.
    for (int k = i + 1; k < j; ++k) {
      const double s = dot(points[static_cast<std::size_t>(k)] - xa, m);
      if (!(s > 0.0)) return -1.0;
      min_distance = std::min(min_distance, s);
      if (min_distance * min_distance <= floor2) return -1.0;
    }
    for (int k = j + 1; k < i + n; ++k) {
      const double s = dot(points[static_cast<std::size_t>(k % n)] - xa, m);
      if (!(s < 0.0)) return -1.0;
      min_distance = std::min(min_distance, -s);
      if (min_distance * min_distance <= floor2) return -1.0;
    }
    return min_distance * min_distance / length2;
  }
};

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
  // The link in HalfedgeMesh::link's order, with the spoke v -> loop[k] of each. Per-thread
  // buffers: this runs once per old vertex.
  thread_local std::vector<Index> loop;
  thread_local std::vector<Index> spokes;
  thread_local std::vector<int> feature_positions;
  loop.clear();
  spokes.clear();
  feature_positions.clear();
  {
    const Index start = m.halfedge(v);
    Index h = boundary ? m.ccw_rotated(start) : start;
    do {
      spokes.push_back(h);
      loop.push_back(m.to_vertex(h));
      h = m.ccw_rotated(h);
    } while (h != start);
    if (boundary) {
      spokes.push_back(start);
      loop.push_back(m.to_vertex(start));
    }
  }
  const std::size_t faces = boundary ? loop.size() - 1 : loop.size();
  if (faces < (boundary ? 2U : 3U)) return false;

  // Feature neighbours: a vertex inside a feature chain needs the forced split along it.
  for (std::size_t k = 0; k < loop.size(); ++k)
    if (m.is_feature_edge(spokes[k]) && !(boundary && (k == 0 || k + 1 == loop.size())))
      feature_positions.push_back(static_cast<int>(k));
  const int boundary_features =
      boundary ? (m.is_feature_edge(m.halfedge(v)) ? 1 : 0) + (m.is_feature_edge(spokes.front()) ? 1 : 0) : 0;
  const std::size_t phi = feature_positions.size() + static_cast<std::size_t>(boundary_features);
  if (boundary && !feature_positions.empty()) return false;  // a crease ends on the boundary: corner
  if (!boundary && phi != 0 && phi != 2) return false;       // a corner of the skeleton

  if (!boundary && phi == 2) {
    // The two feature neighbours may already be joined by an edge of a sliver (v, a, b) along
    // the crease; flip that edge away so that the forced split (a, b) becomes possible
    // (ALGORITHM.md §8.4 fallbacks).
    const Index a = loop[static_cast<std::size_t>(feature_positions[0])];
    const Index b = loop[static_cast<std::size_t>(feature_positions[1])];
    const Index ab = m.find_halfedge(a, b);
    if (ab != HalfedgeMesh::kInvalid) {
      if (m.is_feature_edge(ab) || !m.is_flip_ok(ab)) return false;
      m.flip(ab);
      return remove_vertex(e, v, normal);
    }
  }
  thread_local std::vector<Triangle> triangles;
  thread_local std::deque<std::vector<Index>> buffers;  // growing keeps references valid
  thread_local std::vector<Vec3> points;
  triangles.clear();
  LoopSplitter splitter{m,         e.positions, squared_norm(normal) > 0.0 ? normal : star_normal(e, v),
                        triangles, buffers,     points};
  if (squared_norm(splitter.normal) == 0.0) return false;
  bool ok;
  if (!boundary && phi == 2) {
    // The forced split along the crease; each side gets the normal of v's faces on that side.
    const int i = feature_positions[0], j = feature_positions[1];
    Vec3 first_normal, second_normal;
    for (int k = 0; k < static_cast<int>(loop.size()); ++k) {
      const Vec3& p = e.positions[v];
      const Vec3 n = cross(e.positions[loop[static_cast<std::size_t>(k)]] - p,
                           e.positions[loop[(static_cast<std::size_t>(k) + 1) % loop.size()]] - p);
      (k >= i && k < j ? first_normal : second_normal) += n;
    }
    ok = splitter.split_at(loop, i, j, normalized(first_normal), normalized(second_normal));
  } else {
    ok = splitter.split(loop);  // for a boundary vertex the chain's closing edge is the forced split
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
    const Vec3 n =
        rv != kInvalidIndex && !reference.vertex_normals.empty() ? reference.vertex_normals[rv] : Vec3{};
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
    if (!e.mesh.is_deleted_vertex(v) && !e.mesh.is_isolated(v) && e.flags[v] == 0 &&
        !e.mesh.is_boundary_vertex(v))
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
