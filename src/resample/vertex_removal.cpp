// Vertex deletion with 3D hole re-triangulation by recursive loop splitting [SZL92], with the
// topology guard of the paper (§4.4): a split is refused when its edge already exists in E.
#include "resample/vertex_removal.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace isoremesh {

namespace {

// The loop being split and its sub-loops are lists of local indices into the hole's loop (ids,
// points); the search of a level runs on them directly, and whether a vertex pair is already
// joined by an edge is looked up in the mesh once per pair of the hole.
struct LoopSplitter {
  const HalfedgeMesh& mesh;
  const std::vector<Index>& ids;    // the hole's loop: local index -> vertex
  const std::vector<Vec3>& points;  // local index -> position
  Vec3 normal;
  std::vector<Triangle>& triangles;   // the result (cleared by the caller)
  std::uint32_t* stack;               // free space for split_at's sub-loops (see remove_vertex)
  std::vector<std::uint8_t>& joined;  // n x n: 0 unknown, 1 new pair, 2 existing edge

  // True if the loop vertices a and b (local indices) are not joined by an edge of the mesh.
  bool is_new_pair(std::uint32_t a, std::uint32_t b) {
    std::uint8_t& state = joined[std::min(a, b) * ids.size() + std::max(a, b)];
    if (state == 0) state = mesh.find_halfedge(ids[a], ids[b]) == HalfedgeMesh::kInvalid ? 1 : 2;
    return state == 1;
  }

  // Splits a loop (counter-clockwise polygon of n local indices) recursively at the best valid
  // split line; a loop without one is fanned from its best vertex instead, if that is valid.
  bool split(const std::uint32_t* loop, int n) {
    if (n < 3) return n == 2;
    if (n == 3) {
      triangles.push_back({ids[loop[0]], ids[loop[1]], ids[loop[2]]});
      return true;
    }
    double best_quality = -1.0;
    int best_i = -1, best_j = -1;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // adjacent around the loop
        // Only a split that beats the best so far needs the (costlier) check that its edge is
        // new: the same split wins as if every candidate had been checked.
        const double q = split_quality(loop, n, i, j, best_quality);
        if (q > best_quality && is_new_pair(loop[i], loop[j])) {
          best_quality = q;
          best_i = i;
          best_j = j;
        }
      }
    }
    if (best_i < 0) return fan(loop, n);
    return split_at(loop, n, best_i, best_j, normal, normal);
  }

  // Splits at (i, j) and triangulates each side with its own plane normal.
  bool split_at(const std::uint32_t* loop, int n, int i, int j, const Vec3& first_normal,
                const Vec3& second_normal) {
    // The two sub-loops go on the stack: first = loop[i..j], second = loop[j..n-1], loop[0..i].
    std::uint32_t* first = stack;
    const int first_n = j - i + 1;
    std::uint32_t* second = first + first_n;
    const int second_n = n - j + i + 1;
    std::copy(loop + i, loop + j + 1, first);
    std::copy(loop + i + (first_n - 1), loop + n, second);
    std::copy(loop, loop + i + 1, second + (n - j));
    stack = second + second_n;
    const Vec3 saved = normal;
    normal = first_normal;
    const bool ok_first = split(first, first_n);
    normal = second_normal;
    const bool ok_second = ok_first && split(second, second_n);
    normal = saved;
    stack = first;
    return ok_second;
  }

  // The fan from one loop vertex w (a half-edge collapse onto w), where all its diagonals are new
  // to the mesh and no triangle turns against the normal; the best-shaped such fan.
  bool fan(const std::uint32_t* loop, int n_loop) {
    const std::size_t n = static_cast<std::size_t>(n_loop);
    double best = 0.0;
    std::size_t best_w = n;
    for (std::size_t w = 0; w < n; ++w) {
      bool new_edges = true;
      for (std::size_t k = 2; k + 1 < n && new_edges; ++k)
        new_edges = is_new_pair(loop[w], loop[(w + k) % n]);
      if (!new_edges) continue;
      double quality = 1.0;
      for (std::size_t k = 1; k + 1 < n && quality > 0.0; ++k) {
        const Vec3& a = points[loop[w]];
        const Vec3& b = points[loop[(w + k) % n]];
        const Vec3& c = points[loop[(w + k + 1) % n]];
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
      triangles.push_back({ids[loop[best_w]], ids[loop[(best_w + k) % n]], ids[loop[(best_w + k + 1) % n]]});
    return true;
  }

  // [A]'s criterion: (min distance of the loop vertices to the split plane)^2 / |split|^2, or
  // -1 if the two chains are not strictly separated by the split plane, or if the criterion
  // cannot exceed `beat`. Whether the split edge already exists is the caller's check.
  double split_quality(const std::uint32_t* loop, int n, int i, int j, double beat) const {
    const Vec3& xa = points[loop[i]];
    const Vec3 dir = points[loop[j]] - xa;
    const double length2 = squared_norm(dir);
    const Vec3 m = normalized(cross(dir, normal));
    if (length2 <= 0.0 || squared_norm(m) == 0.0) return -1.0;
    // The running minimum only decreases: stop once its criterion is no better than `beat`.
    // (With a margin for the rounding of the division below, so that no split is cut off that
    // would have won.)
    const double floor2 = beat > 0.0 ? beat * length2 * (1.0 - 1e-12) : 0.0;
    double min_distance = std::numeric_limits<double>::max();
    // Chain i -> j (exclusive) must lie strictly on one side, chain j -> i on the other.
    // For a counter-clockwise loop (seen along the normal) the chain i -> j lies on the side of
    // +m, the chain j -> i on the side of -m.
    for (int k = i + 1; k < j; ++k) {
      const double s = dot(points[loop[k]] - xa, m);
      if (!(s > 0.0)) return -1.0;
      min_distance = std::min(min_distance, s);
      if (min_distance * min_distance <= floor2) return -1.0;
    }
    for (int k = j + 1; k < i + n; ++k) {
      const double s = dot(points[loop[k < n ? k : k - n]] - xa, m);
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

// Spokes beyond which a vertex's star is first thinned by flips: the loop splitter's search is
// cubic in the loop's length (more with lopsided splits), which the apex of a fan in a CAD or STL
// mesh would make minutes of work, and its tables are quadratic.
constexpr std::size_t kMaxSplitLoop = 64;

// Flips spokes of v at convex corners of its link (seen along `normal`: both new triangles keep
// the orientation) until v has at most kMaxSplitLoop spokes or no spoke can be flipped. Every
// other spoke per sweep, so that no link vertex gathers a fan of new edges; O(valence) per sweep,
// and each sweep nearly halves the valence.
void thin_star(HalfedgeMesh& m, const std::vector<Vec3>& positions, Index v, const Vec3& normal) {
  std::vector<Index> spokes;
  for (;;) {
    spokes.clear();
    m.for_each_outgoing(v, [&](Index h) { spokes.push_back(h); });
    std::size_t valence = spokes.size();
    if (valence <= kMaxSplitLoop) return;
    bool flipped = false;
    for (std::size_t k = 0; k < spokes.size() && valence > kMaxSplitLoop; ++k) {
      const Index h = spokes[k];
      if (m.is_boundary_edge(h) || m.is_feature_edge(h) || !m.is_flip_ok(h)) continue;
      const Vec3& a = positions[m.from_vertex(h)];
      const Vec3& b = positions[m.to_vertex(h)];
      const Vec3& c = positions[m.to_vertex(m.next(h))];
      const Vec3& d = positions[m.to_vertex(m.next(HalfedgeMesh::opposite(h)))];
      // The flip turns faces (a, b, c) and (b, a, d) into (c, d, b) and (d, c, a).
      if (!(dot(cross(d - c, b - c), normal) > 0.0 && dot(cross(c - d, a - d), normal) > 0.0)) continue;
      m.flip(h);
      --valence;
      flipped = true;
      ++k;  // not the next spoke: its corner just changed
    }
    if (!flipped) return;
  }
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
  if (m.valence(v) > kMaxSplitLoop) {
    const Vec3 n = squared_norm(normal) > 0.0 ? normal : star_normal(e, v);
    if (squared_norm(n) > 0.0) thin_star(m, e.positions, v, n);
  }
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
  // The splitter's scratch, per thread: positions and local indices of the loop, the sub-loops of
  // every recursion depth (at most loop.size() + 2 entries per depth, fewer than (n + 2)^2 in all)
  // and the pair table.
  thread_local std::vector<Triangle> triangles;
  thread_local std::vector<Vec3> points;
  thread_local std::vector<std::uint32_t> local;
  thread_local std::vector<std::uint8_t> joined;
  const std::size_t n = loop.size();
  triangles.clear();
  points.resize(n);
  for (std::size_t k = 0; k < n; ++k) points[k] = e.positions[loop[k]];
  local.resize((n + 2) * (n + 2));
  for (std::size_t k = 0; k < n; ++k) local[k] = static_cast<std::uint32_t>(k);
  joined.assign(n * n, 0);
  LoopSplitter splitter{m,         loop,
                        points,    squared_norm(normal) > 0.0 ? normal : star_normal(e, v),
                        triangles, local.data() + n,
                        joined};
  if (squared_norm(splitter.normal) == 0.0) return false;
  const int n_loop = static_cast<int>(n);
  bool ok;
  if (!boundary && phi == 2) {
    // The forced split along the crease; each side gets the normal of v's faces on that side.
    const int i = feature_positions[0], j = feature_positions[1];
    Vec3 first_normal, second_normal;
    for (int k = 0; k < n_loop; ++k) {
      const Vec3& p = e.positions[v];
      const Vec3 c = cross(e.positions[loop[static_cast<std::size_t>(k)]] - p,
                           e.positions[loop[(static_cast<std::size_t>(k) + 1) % n]] - p);
      (k >= i && k < j ? first_normal : second_normal) += c;
    }
    ok = splitter.split_at(local.data(), n_loop, i, j, normalized(first_normal), normalized(second_normal));
  } else {
    // For a boundary vertex the chain's closing edge is the forced split.
    ok = splitter.split(local.data(), n_loop);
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
