// Polar map of a 1-ring (ALGORITHM.md §9, "Flattening the 1-ring"): q_i = r_i (cos φ_i, sin φ_i)
// with φ_i = (2π/Θ) Σ_{j<i} θ_j, where θ_j are the 3D angles between consecutive spokes.
#include "relax/ring_flattening.h"

#include <numbers>

namespace isoremesh::relaxation {

double FlatRing::sector_end(int i) const {
  return i + 1 < size() ? phi[static_cast<std::size_t>(i + 1)] : 2.0 * std::numbers::pi;
}

int FlatRing::sector_of(Vec2 p) const {
  double a = std::atan2(p.y, p.x);
  if (a < 0.0) a += 2.0 * std::numbers::pi;
  // Rings are small (valence ~6): a linear scan beats a binary search here.
  int i = 0;
  while (i + 1 < size() && phi[static_cast<std::size_t>(i + 1)] <= a) ++i;
  return i;
}

bool flatten_ring(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  out.q.resize(n);
  out.phi.resize(n);
  out.radius.resize(n);
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = ring[i] - centre;
    const Vec3 b = ring[(i + 1) % n] - centre;
    const double r = norm(a);
    if (!(r > 0.0) || !std::isfinite(r)) return false;
    out.radius[i] = r;
    const double theta = angle_between(a, b);
    if (!(theta > 0.0)) return false;
    // Store the cumulative angle before spoke i; rescaled below once Θ is known.
    out.phi[i] = total;
    total += theta;
  }
  if (!(total > 0.0) || !std::isfinite(total)) return false;
  out.total_angle = total;
  const double scale = 2.0 * std::numbers::pi / total;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = out.phi[i] * scale;
    out.phi[i] = phi;
    out.q[i] = {out.radius[i] * std::cos(phi), out.radius[i] * std::sin(phi)};
  }
  return true;
}

}  // namespace isoremesh::relaxation
