// Global Delaunay restoration by edge flips on a surface mesh (paper §4.4; ALGORITHM.md §8.3).
// An edge is flipped when the two angles opposite to it sum to more than pi. The test uses
// sin(alpha + beta) < 0, evaluated without trigonometry from cross and dot products.
#include "mesh/delaunay_flips.h"

#include <cmath>
#include <cstdint>

namespace isoremesh {

namespace {

// sin(alpha+beta) scaled by the positive product of the four edge lengths, where alpha is the
// angle at c between c->a, c->b and beta the angle at d between d->b, d->a. The scale (the
// product of the four lengths) is only needed for a negative sine: it is computed then.
struct AngleSumSine {
  Vec3 u1, v1, u2, v2;
  double sine;
  [[nodiscard]] double scale() const {
    return std::sqrt(squared_norm(u1) * squared_norm(v1) * squared_norm(u2) * squared_norm(v2));
  }
};
AngleSumSine opposite_angle_sum_sine(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  AngleSumSine r{a - c, b - c, b - d, a - d, 0.0};
  const double s1 = norm(cross(r.u1, r.v1));
  const double s2 = norm(cross(r.u2, r.v2));
  r.sine = s1 * dot(r.u2, r.v2) + dot(r.u1, r.v1) * s2;
  return r;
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
  // A FIFO of edges, each at most once (queued), so a ring of num_edges slots holds it.
  std::vector<std::uint8_t> queued(num_edges, 1);
  std::vector<Index> ring(num_edges);
  for (Index e = 0; e < num_edges; ++e) ring[e] = e;
  std::size_t head = 0, size = num_edges;
  const double sin_tolerance = std::sin(options.tolerance);
  // The 3D angle rule has no potential that guarantees termination: bound the work.
  const std::size_t max_flips = static_cast<std::size_t>(std::max(options.max_sweeps, 1)) * num_edges;
  std::size_t flips = 0;
  while (size > 0 && flips < max_flips) {
    const Index e = ring[head];
    head = head + 1 == num_edges ? 0 : head + 1;
    --size;
    queued[e] = 0;
    const Index h = HalfedgeMesh::edge_halfedge(e);
    if (mesh.is_deleted_halfedge(h) || mesh.is_boundary_edge(h) || mesh.is_feature_edge(h)) continue;
    const Index o = HalfedgeMesh::opposite(h);
    const Index a = mesh.from_vertex(h), b = mesh.to_vertex(h);
    const Index c = mesh.to_vertex(mesh.next(h)), d = mesh.to_vertex(mesh.next(o));
    const AngleSumSine angles =
        opposite_angle_sum_sine(positions[a], positions[b], positions[c], positions[d]);
    // alpha + beta > pi  <=>  sin(alpha + beta) < 0 (both angles lie in (0, pi)). A sine that is
    // not negative never passes the test below for a tolerance >= 0: no scale needed.
    if (!(angles.sine < 0.0) && sin_tolerance >= 0.0) continue;
    if (!(angles.sine < -sin_tolerance * angles.scale())) continue;
    if (!mesh.is_flip_ok(h)) continue;
    if (!flip_keeps_orientation(positions[a], positions[b], positions[c], positions[d])) continue;
    const Index rim[4] = {mesh.next(h), mesh.next(mesh.next(h)), mesh.next(o), mesh.next(mesh.next(o))};
    mesh.flip(h);
    ++flips;
    for (Index r : rim) {
      const Index re = HalfedgeMesh::edge_of(r);
      if (!queued[re]) {
        queued[re] = 1;
        const std::size_t tail = head + size;
        ring[tail < num_edges ? tail : tail - num_edges] = re;
        ++size;
      }
    }
  }
  return flips;
}

}  // namespace isoremesh
