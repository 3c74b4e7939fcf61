// Global Delaunay restoration by edge flips on a surface mesh (paper §4.4; ALGORITHM.md §8.3).
// An edge is flipped when the two angles opposite to it sum to more than pi. The test uses
// sin(alpha + beta) < 0, evaluated without trigonometry from cross and dot products.
#include "mesh/delaunay_flips.h"

#include <cmath>
#include <deque>

namespace isoremesh {

namespace {

// sin(alpha+beta) scaled by the positive product of the four edge lengths, where alpha is the
// angle at c between c->a, c->b and beta the angle at d between d->b, d->a.
double opposite_angle_sum_sine(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double* scale) {
  const Vec3 u1 = a - c, v1 = b - c, u2 = b - d, v2 = a - d;
  const double s1 = norm(cross(u1, v1));
  const double s2 = norm(cross(u2, v2));
  *scale = std::sqrt(squared_norm(u1) * squared_norm(v1) * squared_norm(u2) * squared_norm(v2));
  return s1 * dot(u2, v2) + dot(u1, v1) * s2;
}

// A flip of edge (a,b) with opposite vertices c (face a,b,c) and d (face b,a,d) yields faces
// (c,d,b) and (d,c,a). It must not fold: both new normals must agree with the old quad's normal.
bool flip_keeps_orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 n_old = cross(b - a, c - a) + cross(a - b, d - b);
  const Vec3 n1 = cross(d - c, b - c);
  const Vec3 n2 = cross(c - d, a - d);
  return dot(n1, n_old) > 0.0 && dot(n2, n_old) > 0.0 && dot(n1, n2) > 0.0;
}

}  // namespace

std::size_t restore_delaunay(HalfedgeMesh& mesh, const std::vector<Vec3>& positions,
                             const FlipOptions& options) {
  const Index num_edges = mesh.halfedges_size() / 2;
  std::vector<std::uint8_t> queued(num_edges, 1);
  std::deque<Index> queue;
  for (Index e = 0; e < num_edges; ++e) queue.push_back(e);
  const double sin_tolerance = std::sin(options.tolerance);
  // The 3D angle rule has no potential that guarantees termination: bound the work.
  const std::size_t max_flips = static_cast<std::size_t>(std::max(options.max_sweeps, 1)) * num_edges;
  std::size_t flips = 0;
  while (!queue.empty() && flips < max_flips) {
    const Index e = queue.front();
    queue.pop_front();
    queued[e] = 0;
    const Index h = HalfedgeMesh::edge_halfedge(e);
    if (mesh.is_deleted_halfedge(h) || mesh.is_boundary_edge(h) || mesh.is_feature_edge(h)) continue;
    const Index o = HalfedgeMesh::opposite(h);
    const Index a = mesh.from_vertex(h), b = mesh.to_vertex(h);
    const Index c = mesh.to_vertex(mesh.next(h)), d = mesh.to_vertex(mesh.next(o));
    double scale = 0.0;
    const double s = opposite_angle_sum_sine(positions[a], positions[b], positions[c], positions[d], &scale);
    // alpha + beta > pi  <=>  sin(alpha + beta) < 0 (both angles lie in (0, pi)).
    if (!(s < -sin_tolerance * scale)) continue;
    if (!mesh.is_flip_ok(h)) continue;
    if (!flip_keeps_orientation(positions[a], positions[b], positions[c], positions[d])) continue;
    const Index rim[4] = {mesh.next(h), mesh.next(mesh.next(h)), mesh.next(o), mesh.next(mesh.next(o))};
    mesh.flip(h);
    ++flips;
    for (Index r : rim) {
      const Index re = HalfedgeMesh::edge_of(r);
      if (!queued[re]) {
        queued[re] = 1;
        queue.push_back(re);
      }
    }
  }
  return flips;
}

}  // namespace isoremesh
