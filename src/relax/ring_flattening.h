// Flattening of a vertex 1-ring by the polar map (geodesic polar / exponential-map style, as in
// the authors' implementation; ALGORITHM.md §9): radial lengths are kept and the angles at the
// centre are rescaled to sum to 2π, so the map never folds and is an isometry at flat vertices.
#pragma once

#include <cmath>
#include <span>
#include <vector>

#include "isoremesh/vec3.h"

namespace isoremesh::relaxation {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// Not std::hypot: ring coordinates are far from overflow, and hypot is ~10x slower.
inline double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }

//! The unsigned angle between two 3D vectors, in [0, π]; stable for small and large angles.
inline double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

//! A closed 1-ring w_0..w_{n-1} (counter-clockwise) flattened around the centre, which maps to
//! the origin. Sector i is the fan triangle (0, q_i, q_{i+1}) (indices mod n).
struct FlatRing {
  std::vector<Vec2> q;         //!< flattened ring vertices
  std::vector<double> phi;     //!< polar angle of q_i: 0 = phi_0 < phi_1 < ... < phi_{n-1} < 2π
  std::vector<double> radius;  //!< r_i = |x_{w_i} − x_v| (3D), kept by the map
  double total_angle = 0.0;    //!< Θ: sum of the 3D angles at the centre before rescaling
  //! Scratch of flatten_ring(): the spokes by coordinate (padded, closed) and the 3D angles.
  std::vector<double> scratch;

  [[nodiscard]] int size() const { return static_cast<int>(q.size()); }
  //! The polar angle where sector i ends (phi_{i+1}, or 2π for the last sector).
  [[nodiscard]] double sector_end(int i) const;
  //! The sector whose angular range [phi_i, phi_{i+1}) holds the direction of p.
  [[nodiscard]] int sector_of(Vec2 p) const;
};

//! Flattens the closed ring around `centre` into `out` (storage is reused). Returns false, and
//! leaves `out` unspecified, if the ring has fewer than 3 vertices, a zero-length or non-finite
//! spoke, or two consecutive spokes at angle 0 (a degenerate fan triangle).
//! Uses the AVX2 path when the CPU has AVX2 (checked once), else SSE2 or scalar code; all
//! paths give bit for bit the same result.
bool flatten_ring(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out);

//! The paths of flatten_ring(), callable one by one (for tests and benchmarks). The SSE2 path
//! exists where the build targets SSE2, the AVX2 path on x86-64 with GCC or Clang; call the
//! AVX2 path only when avx2_supported().
namespace detail {
bool flatten_ring_scalar(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out);
bool flatten_ring_sse2(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out);
bool flatten_ring_avx2(const Vec3& centre, std::span<const Vec3> ring, FlatRing& out);
//! Whether this build has the AVX2 path and the CPU (and OS) can run it.
bool avx2_supported();
}  // namespace detail

}  // namespace isoremesh::relaxation
