// Angle-weighted pseudo-normals, Thürmer & Wüthrich 1998 (ALGORITHM.md §1): independent of how
// the surface around a vertex is triangulated.
#include <cmath>
#include <utility>
#include <vector>

#include "preprocess/preprocess.h"

namespace isoremesh {

void compute_vertex_normals(ReferenceMesh& reference) {
  const Index nv = reference.num_vertices();
  std::vector<Vec3> sum(nv);
  std::vector<Vec3> fallback(nv);
  std::vector<Vec3> normals(nv);
  compute_vertex_normals(reference, sum, fallback, normals);
  reference.vertex_normals = std::move(normals);
}

void compute_vertex_normals(const ReferenceMesh& reference, std::vector<Vec3>& sum,
                            std::vector<Vec3>& fallback, std::vector<Vec3>& normals) {
  const Index nv = reference.num_vertices();
  for (Index f = 0; f < reference.num_faces(); ++f) {
    const Vec3& n = reference.face_normals[f];
    for (int i = 0; i < 3; ++i) {
      const Index v = reference.faces[f][static_cast<std::size_t>(i)];
      const Vec3 a = reference.corner(f, (i + 1) % 3) - reference.positions[v];
      const Vec3 b = reference.corner(f, (i + 2) % 3) - reference.positions[v];
      const double s = norm(cross(a, b));
      if (s <= 1e-14 * norm(a) * norm(b)) continue;  // degenerate corner: no reliable angle
      sum[v] += std::atan2(s, dot(a, b)) * n;
      fallback[v] = n;
    }
  }
  for (Index v = 0; v < nv; ++v) {
    const Vec3 n = normalized(sum[v]);
    normals[v] = squared_norm(n) > 0.0 ? n : fallback[v];
  }
}

}  // namespace isoremesh
