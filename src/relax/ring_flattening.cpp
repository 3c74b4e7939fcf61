// Polar map of a 1-ring (ALGORITHM.md §9, "Flattening the 1-ring"): q_i = r_i (cos φ_i, sin φ_i)
// with φ_i = (2π/Θ) Σ_{j<i} θ_j, where θ_j are the 3D angles between consecutive spokes. The
// angles and their sines/cosines come from the polynomial kernels of fast_trig.h (1–2 ulp).
#include "relax/ring_flattening.h"

#include <numbers>

#include "relax/fast_trig.h"

namespace isoremesh::relaxation {

double FlatRing::sector_end(int i) const {
  return i + 1 < size() ? phi[static_cast<std::size_t>(i + 1)] : 2.0 * std::numbers::pi;
}

int FlatRing::sector_of(Vec2 p) const {
  const int n = size();
  // Every sector of a ring that has a Voronoi cell spans less than π, so p's direction lies in
  // sector i exactly when it is not clockwise of q_i and strictly clockwise of q_{i+1}.
  const double c_first = cross(q[0], p);
  double c_here = c_first;
  for (int i = 0; i < n; ++i) {
    const double c_next = i + 1 < n ? cross(q[static_cast<std::size_t>(i + 1)], p) : c_first;
    if (c_here >= 0.0 && c_next < 0.0) return i;
    c_here = c_next;
  }
  // Rings with a sector of π or more (or rounding at a ray): fall back to the polar angle.
  double a = std::atan2(p.y, p.x);
  if (a < 0.0) a += 2.0 * std::numbers::pi;
  int i = 0;
  while (i + 1 < n && phi[static_cast<std::size_t>(i + 1)] <= a) ++i;
  return i;
}

bool flatten_ring(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  out.q.resize(n);
  out.phi.resize(n);
  out.radius.resize(n);
  double total = 0.0;
  Vec3 a = ring[0] - centre;
  const Vec3 first = a;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 b = i + 1 < n ? ring[i + 1] - centre : first;
    const double r = norm(a);
    if (!(r > 0.0) || !std::isfinite(r)) return false;
    out.radius[i] = r;
    const double theta = polar_angle(norm(cross(a, b)), dot(a, b));
    if (!(theta > 0.0)) return false;
    // Store the cumulative angle before spoke i; rescaled below once Θ is known.
    out.phi[i] = total;
    total += theta;
    a = b;
  }
  if (!(total > 0.0) || !std::isfinite(total)) return false;
  out.total_angle = total;
  const double scale = 2.0 * std::numbers::pi / total;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = out.phi[i] * scale;
    out.phi[i] = phi;
    double s = 0.0, c = 0.0;
    sin_cos(phi, s, c);
    out.q[i] = {out.radius[i] * c, out.radius[i] * s};
  }
  return true;
}

}  // namespace isoremesh::relaxation
