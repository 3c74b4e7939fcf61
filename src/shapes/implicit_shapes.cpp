// Closed surfaces given as zero sets and extracted by marching tetrahedra: a smooth row of tori
// of any genus, and the scan-like "Bumpy Torus" of the paper's Figure 9 (a torus with random
// smooth bumps and dents).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "isoremesh/shapes.h"
#include "mesh/rng.h"
#include "shapes/builder.h"

namespace isoremesh::shapes {
namespace {

// Signed distance to the torus around the z axis through the point (cx, 0, 0).
double torus_distance(const Vec3& p, double cx, double major_radius, double minor_radius) {
  const double x = p.x - cx;
  const double rho = std::sqrt(x * x + p.y * p.y);
  return std::sqrt((rho - major_radius) * (rho - major_radius) + p.z * p.z) - minor_radius;
}

// Polynomial smooth minimum (blends a and b where they differ by less than k).
double smooth_min(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * k * h * h;
}

struct Bump {
  Vec3 centre;    // on the torus
  double height;  // > 0 a bump, < 0 a dent
  double radius;  // support radius
};

constexpr double kBumpyMajor = 1.0;
constexpr double kBumpyMinor = 0.4;
constexpr double kMaxBumpRadius = 0.35;

std::vector<Bump> random_bumps(std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Bump> bumps(48);
  for (Bump& bump : bumps) {
    const double u = 2.0 * std::numbers::pi * rng.uniform();
    const double v = 2.0 * std::numbers::pi * rng.uniform();
    const double rho = kBumpyMajor + kBumpyMinor * std::cos(v);
    bump.centre = {rho * std::cos(u), rho * std::sin(u), kBumpyMinor * std::sin(v)};
    // Mostly bumps, some dents; at most 0.1 high so that neither the tube (r = 0.4) nor the
    // hole (radius 0.6) can pinch off and the genus stays 1.
    bump.height = (rng.uniform() < 0.75 ? 1.0 : -0.6) * (0.04 + 0.06 * rng.uniform());
    bump.radius = 0.15 + (kMaxBumpRadius - 0.15) * rng.uniform();
  }
  return bumps;
}

// The torus distance minus a sum of C² bumps height·(1 - d²/radius²)³ of compact support.
double bumpy_torus_function(const Vec3& p, const std::vector<Bump>& bumps) {
  double value = torus_distance(p, 0.0, kBumpyMajor, kBumpyMinor);
  // Bump centres lie on the torus, so no bump reaches a point farther from it than their radius.
  if (std::abs(value) >= kMaxBumpRadius) return value;
  for (const Bump& bump : bumps) {
    const double q = squared_norm(p - bump.centre) / (bump.radius * bump.radius);
    if (q < 1.0) value -= bump.height * (1.0 - q) * (1.0 - q) * (1.0 - q);
  }
  return value;
}

}  // namespace

TriangleMesh genus_surface(int genus, int resolution) {
  detail::require(genus >= 0 && genus <= 16, "genus_surface",
                  fmt::format("genus must be in [0, 16], got {}", genus));
  detail::require(resolution >= 8 && resolution <= 1000, "genus_surface",
                  fmt::format("resolution must be in [8, 1000], got {}", resolution));
  constexpr double kMajor = 1.0;
  constexpr double kMinor = 0.35;
  constexpr double kBlend = 0.2;
  const double h = 2.0 * (kMajor + kMinor) / resolution;
  const double pad = 2.0 * h + kBlend;
  if (genus == 0) {
    const Vec3 corner{kMajor + kMinor + pad, kMajor + kMinor + pad, kMajor + kMinor + pad};
    return marching_tetrahedra([&](const Vec3& p) { return norm(p) - (kMajor + kMinor); }, -corner, corner,
                               static_cast<int>(std::lround(2.0 * corner.x / h)));
  }
  // Ring i is centred at x = (2i - genus + 1)·R, so consecutive core circles touch in one point
  // and the solid is a handlebody of the given genus (a chain of circles has that many cycles).
  const auto f = [&](const Vec3& p) {
    double value = torus_distance(p, (1.0 - genus) * kMajor, kMajor, kMinor);
    for (int i = 1; i < genus; ++i)
      value = smooth_min(value, torus_distance(p, (2.0 * i - genus + 1.0) * kMajor, kMajor, kMinor), kBlend);
    return value;
  };
  const Vec3 corner{genus * kMajor + kMinor + pad, kMajor + kMinor + pad, kMinor + pad};
  return marching_tetrahedra(f, -corner, corner, static_cast<int>(std::lround(2.0 * corner.x / h)));
}

TriangleMesh bumpy_torus(int target_vertices, std::uint64_t seed) {
  detail::require(target_vertices >= 2000 && target_vertices <= 20'000'000, "bumpy_torus",
                  fmt::format("target_vertices must be in [2000, 20000000], got {}", target_vertices));
  const std::vector<Bump> bumps = random_bumps(seed);
  const auto f = [&](const Vec3& p) { return bumpy_torus_function(p, bumps); };
  const double reach = kBumpyMajor + kBumpyMinor + 0.15;  // bumps are at most 0.1 high
  const Vec3 corner{reach, reach, kBumpyMinor + 0.15};
  const double target = target_vertices;
  // The vertex count grows as 1/h²: measure it on a coarse grid, then rescale (twice at most,
  // for the count of a coarse grid is only a close estimate). All of it is deterministic.
  int resolution = std::max(8, static_cast<int>(std::lround(0.5 * std::sqrt(target))));
  TriangleMesh mesh = marching_tetrahedra(f, -corner, corner, resolution);
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double ratio = target / static_cast<double>(mesh.num_vertices());
    if (attempt > 0 && std::abs(ratio - 1.0) < 0.03) break;
    const int next = std::clamp(static_cast<int>(std::lround(resolution * std::sqrt(ratio))), 8, 2000);
    if (next == resolution) break;
    resolution = next;
    mesh = marching_tetrahedra(f, -corner, corner, resolution);
  }
  return mesh;
}

}  // namespace isoremesh::shapes
