// Parallel detection of non-Delaunay edges, then serial flips (paper §4.4 flip rule,
// ALGORITHM.md §8.3, §13). The angle test is sin(α + β) < −sin(tolerance), written as
// |u1×v1|(u2·v2) + (u1·v1)|u2×v2| against the product of the four edge lengths, as in
// restore_delaunay(). The parallel pass tests each edge on its own; the serial flips test again.
#include "relax/delaunay_pass.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace isoremesh::relaxation {

namespace {

constexpr double kTolerance = 1e-12;  // radians above π (restore_delaunay's default)
constexpr int kMaxSweeps = 100;
constexpr std::size_t kEdgesPerTask = 2048;

// The flip test for the edge (a, b) with opposite vertices c (face a, b, c) and d (face b, a, d).
bool is_non_delaunay(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double sin_tolerance) {
  const Vec3 u1 = a - c, v1 = b - c, u2 = b - d, v2 = a - d;
  const double s1 = norm(cross(u1, v1));
  const double s2 = norm(cross(u2, v2));
  const double scale = std::sqrt(squared_norm(u1) * squared_norm(v1) * (squared_norm(u2) * squared_norm(v2)));
  return s1 * dot(u2, v2) + dot(u1, v1) * s2 < -sin_tolerance * scale;
}

// A flip of edge (a,b) yields faces (c,d,b) and (d,c,a); both new normals must agree with the
// old quad's normal (restore_delaunay's guard).
bool flip_keeps_orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 n_old = cross(b - a, c - a) + cross(a - b, d - b);
  const Vec3 n1 = cross(d - c, b - c);
  const Vec3 n2 = cross(c - d, a - d);
  return dot(n1, n_old) > 0.0 && dot(n2, n_old) > 0.0 && dot(n1, n2) > 0.0;
}

}  // namespace

std::size_t restore_delaunay_parallel(HalfedgeMesh& mesh, const std::vector<Vec3>& positions,
                                      WorkerPool& pool, FlipScratch& scratch, std::vector<Index>* flipped) {
  const Index num_edges = mesh.halfedges_size() / 2;
  const double sin_tolerance = std::sin(kTolerance);
  if (scratch.queued.size() != num_edges) scratch.queued.assign(num_edges, 0);

  // Each task tests its own range of edges and writes only its candidate list: no per-half-edge
  // terms in shared arrays, whose cache lines (half-edges of faces that the other threads take)
  // would move between the cores. The exact test runs only where an opposite angle is obtuse
  // (a negative dot product): with both acute, sin(α + β) > 0 and the edge is Delaunay, and
  // most edges of a relaxed mesh are such.
  const std::size_t edge_tasks = (num_edges + kEdgesPerTask - 1) / kEdgesPerTask;
  scratch.candidates.resize(edge_tasks);
  pool.run(edge_tasks, [&](std::size_t task, int) {
    std::vector<Index>& out = scratch.candidates[task];
    out.clear();
    const Index end = static_cast<Index>(std::min<std::size_t>(num_edges, (task + 1) * kEdgesPerTask));
    for (Index e = static_cast<Index>(task * kEdgesPerTask); e < end; ++e) {
      const Index h = HalfedgeMesh::edge_halfedge(e);
      if (mesh.is_deleted_halfedge(h) || mesh.is_boundary_edge(h) || mesh.is_feature_edge(h)) continue;
      const Index o = HalfedgeMesh::opposite(h);
      const Vec3& a = positions[mesh.from_vertex(h)];
      const Vec3& b = positions[mesh.to_vertex(h)];
      const Vec3& c = positions[mesh.to_vertex(mesh.next(h))];
      const Vec3& d = positions[mesh.to_vertex(mesh.next(o))];
      if (dot(a - c, b - c) >= 0.0 && dot(b - d, a - d) >= 0.0) continue;
      if (is_non_delaunay(a, b, c, d, sin_tolerance)) out.push_back(e);
    }
  });

  std::deque<Index> queue;
  for (const std::vector<Index>& c : scratch.candidates)
    for (Index e : c) {
      scratch.queued[e] = 1;
      queue.push_back(e);
    }
  // The 3D angle rule has no potential that guarantees termination: bound the work.
  const std::size_t max_flips = static_cast<std::size_t>(kMaxSweeps) * num_edges;
  std::size_t flips = 0;
  while (!queue.empty()) {
    const Index e = queue.front();
    queue.pop_front();
    scratch.queued[e] = 0;
    if (flips >= max_flips) continue;  // drain, so that `queued` is all zero for the next call
    const Index h = HalfedgeMesh::edge_halfedge(e);
    if (mesh.is_deleted_halfedge(h) || mesh.is_boundary_edge(h) || mesh.is_feature_edge(h)) continue;
    const Index o = HalfedgeMesh::opposite(h);
    const Index a = mesh.from_vertex(h), b = mesh.to_vertex(h);
    const Index c = mesh.to_vertex(mesh.next(h)), d = mesh.to_vertex(mesh.next(o));
    if (!is_non_delaunay(positions[a], positions[b], positions[c], positions[d], sin_tolerance)) continue;
    if (!mesh.is_flip_ok(h)) continue;
    if (!flip_keeps_orientation(positions[a], positions[b], positions[c], positions[d])) continue;
    const Index rim[4] = {mesh.next(h), mesh.next(mesh.next(h)), mesh.next(o), mesh.next(mesh.next(o))};
    mesh.flip(h);
    ++flips;
    if (flipped) flipped->push_back(h);
    for (Index r : rim) {
      const Index re = HalfedgeMesh::edge_of(r);
      if (!scratch.queued[re]) {
        scratch.queued[re] = 1;
        queue.push_back(re);
      }
    }
  }
  return flips;
}

}  // namespace isoremesh::relaxation
