// Procedural inputs for the relaxation tests: planar grids with random or skinny
// triangulations, rigid placement in 3D, brute-force point location, and an evolving mesh
// that starts as a copy of the reference mesh.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "isoremesh/mesh.h"
#include "mesh/evolving_mesh.h"
#include "mesh/reference_mesh.h"
#include "mesh/rng.h"

namespace isoremesh::test {

//! (n+1)² vertices on [0,1]², each cell split along a random diagonal when random_diagonals is
//! set, then interior vertices jittered by up to `jitter` cell widths per coordinate (a jitter
//! is redrawn while it would leave an incident triangle with less than 5% of its area).
inline TriangleMesh grid_plane(int n, double jitter, Rng& rng, bool random_diagonals) {
  TriangleMesh m;
  const double h = 1.0 / n;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back({i * h, j * h, 0.0});
  auto id = [n](int i, int j) { return static_cast<Index>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const Index a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (!random_diagonals || rng.uniform() < 0.5) {
        m.faces.push_back({a, b, c});
        m.faces.push_back({a, c, d});
      } else {
        m.faces.push_back({a, b, d});
        m.faces.push_back({b, c, d});
      }
    }
  }
  if (jitter <= 0.0) return m;
  std::vector<std::vector<Index>> incident(m.positions.size());
  for (Index f = 0; f < m.faces.size(); ++f)
    for (Index v : m.faces[f]) incident[v].push_back(f);
  auto area = [&](Index f) {
    const Triangle& t = m.faces[f];
    return 0.5 * cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]).z;
  };
  for (int j = 1; j < n; ++j) {
    for (int i = 1; i < n; ++i) {
      const Index v = id(i, j);
      const Vec3 base = m.positions[v];
      for (int attempt = 0; attempt < 100; ++attempt) {
        m.positions[v] = base + Vec3{(2.0 * rng.uniform() - 1.0) * jitter * h,
                                     (2.0 * rng.uniform() - 1.0) * jitter * h, 0.0};
        bool ok = true;
        for (Index f : incident[v]) ok = ok && area(f) > 0.05 * 0.5 * h * h;
        if (ok) break;
        m.positions[v] = base;
      }
    }
  }
  return m;
}

//! A rigid motion that puts the z = 0 plane in a generic orientation.
struct Placement {
  Vec3 u{0.36, 0.48, -0.8};  // orthonormal frame: u, v, n = u × v
  Vec3 v{-0.8, 0.6, 0.0};
  Vec3 origin{0.3, -1.7, 2.2};
  [[nodiscard]] Vec3 operator()(const Vec3& p) const {
    return origin + p.x * u + p.y * v + p.z * cross(u, v);
  }
  [[nodiscard]] Vec3 vector(double x, double y) const { return x * u + y * v; }
};

inline TriangleMesh placed(TriangleMesh m, const Placement& place) {
  for (Vec3& p : m.positions) p = place(p);
  return m;
}

//! The surface point of R closest (in barycentric terms) to p: exact for points on R.
inline SurfacePoint locate(const ReferenceMesh& r, const Vec3& p) {
  SurfacePoint best;
  double best_violation = std::numeric_limits<double>::infinity();
  for (Index f = 0; f < r.num_faces(); ++f) {
    const Vec3 a = r.corner(f, 0), b = r.corner(f, 1), c = r.corner(f, 2);
    const Vec3 n = cross(b - a, c - a);
    const double nn = squared_norm(n);
    const double b0 = dot(cross(c - b, p - b), n) / nn;
    const double b1 = dot(cross(a - c, p - c), n) / nn;
    const double b2 = 1.0 - b0 - b1;
    const double off = std::abs(dot(p - a, n)) / std::sqrt(nn);
    const double violation = std::max({-b0, -b1, -b2, 0.0}) + off;
    if (violation < best_violation) {
      best_violation = violation;
      best.face = f;
      best.bary = {std::max(b0, 0.0), std::max(b1, 0.0), std::max(b2, 0.0)};
      const double s = best.bary[0] + best.bary[1] + best.bary[2];
      for (double& x : best.bary) x /= s;
    }
  }
  return best;
}

//! E == R: the evolving mesh has R's connectivity and each vertex sits on its R vertex.
inline EvolvingMesh evolving_copy(const TriangleMesh& input, const ReferenceMesh& r) {
  EvolvingMesh e;
  e.mesh = HalfedgeMesh(static_cast<Index>(input.positions.size()), input.faces);
  for (Index v = 0; v < r.num_vertices(); ++v) {
    e.refs.push_back(r.vertex_point(v));
    e.positions.push_back(r.point(e.refs.back()));
    e.flags.push_back(0);
  }
  return e;
}

}  // namespace isoremesh::test
