// Shape tests shared by the relaxation steps: whether a moved triangle still agrees with the
// orientation of R, and its smallest angle (as sin², without square roots).
#pragma once

#include <algorithm>

#include "isoremesh/vec3.h"

namespace isoremesh::relaxation {

// A triangle "agrees" with R when its normal has a clearly positive component along the
// reference normals: dot(N, n_ref) > kAgree · (longest edge)² · |n_ref|.
inline constexpr double kAgree = 1e-10;

// Written without square roots: dot > 0 and dot² > kAgree² · l2² · |n_ref|².
inline bool agrees_with_reference(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& reference_normal) {
  const Vec3 ab = b - a, ac = c - a;
  const double d = dot(cross(ab, ac), reference_normal);
  if (!(d > 0.0)) return false;
  const Vec3 bc = c - b;
  const double l2 = std::max({squared_norm(ab), squared_norm(bc), squared_norm(ac)});
  const double rn2 = squared_norm(reference_normal);
  if (!(l2 > 0.0) || !(rn2 > 0.0)) return false;
  return d * d > (kAgree * kAgree) * (l2 * l2) * rn2;
}

// sin² of the smallest angle of the triangle (a, b, c); 0 for degenerate triangles.
inline double min_angle_sin2(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double lab = squared_norm(b - a), lbc = squared_norm(c - b), lca = squared_norm(a - c);
  const double longest = std::max({lab, lbc, lca});
  const double middle = lab + lbc + lca - longest - std::min({lab, lbc, lca});
  const double p = longest * middle;
  return p > 0.0 ? squared_norm(cross(b - a, c - a)) / p : 0.0;
}

}  // namespace isoremesh::relaxation
