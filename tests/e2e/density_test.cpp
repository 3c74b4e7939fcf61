// Adaptive remeshing end to end (paper §3.1, §4, §5): a user density on a plane is reproduced as
// a ratio of vertex densities after relaxation (ρ = d², ALGORITHM.md §9), the curvature density
// concentrates vertices where the surface bends, and the guarantees (exact N, the input's
// topology, every vertex on the input) hold with and without features.
#include "isoremesh/density.h"

#include <gtest/gtest.h>

#include <cmath>

#include "isoremesh/errors.h"
#include "isoremesh/metrics.h"
#include "isoremesh/remesh.h"
#include "isoremesh/shapes.h"

namespace isoremesh {
namespace {

void expect_guarantees(const TriangleMesh& input, const RemeshResult& r, std::size_t n) {
  EXPECT_EQ(r.mesh.num_vertices(), n);
  const Topology in = compute_topology(input);
  const Topology out = compute_topology(r.mesh);
  EXPECT_TRUE(same_topology(in, out)) << "genus " << in.genus << " -> " << out.genus << ", components "
                                      << in.components << " -> " << out.components;
  EXPECT_TRUE(out.oriented);
  EXPECT_EQ(out.degenerate_faces, 0u);
  EXPECT_EQ(out.duplicate_faces, 0u);
  ASSERT_EQ(r.surface_points.size(), n);
  for (std::size_t v = 0; v < n; ++v) EXPECT_EQ(r.mesh.positions[v], evaluate(input, r.surface_points[v]));
}

std::size_t count_in(const TriangleMesh& m, double x0, double x1, double y0, double y1) {
  std::size_t n = 0;
  for (const Vec3& p : m.positions) n += p.x >= x0 && p.x < x1 && p.y >= y0 && p.y < y1 ? 1 : 0;
  return n;
}

TEST(AdaptiveRemesh, UserDensityRatioOnAPlaneSurvivesRelaxation) {
  const TriangleMesh plane = shapes::disk_with_holes(0, 40);  // the square [-1/2, 1/2]²
  for (double ratio : {2.0, 4.0}) {
    RemeshOptions options;
    options.target_vertices = 3000;
    options.density.mode = DensityMode::user;
    for (const Vec3& p : plane.positions) options.density.values.push_back(p.x < -1e-9 ? 1.0 : ratio);
    const RemeshResult r = remesh(plane, options);
    expect_guarantees(plane, r, 3000);
    EXPECT_EQ(r.density.mode, DensityMode::user);
    EXPECT_DOUBLE_EQ(r.density.ratio(), ratio);
    // Away from the boundary and the step: vertices per area follow d (within 15%).
    const double sparse = static_cast<double>(count_in(r.mesh, -0.42, -0.08, -0.42, 0.42));
    const double dense = static_cast<double>(count_in(r.mesh, 0.08, 0.42, -0.42, 0.42));
    EXPECT_NEAR(dense / sparse, ratio, 0.15 * ratio) << dense << " vs " << sparse;
    const AngleStats angles = compute_angle_stats(r.mesh);
    EXPECT_GT(angles.avg_min_angle_deg, 48.0);
  }
}

TEST(AdaptiveRemesh, WeightExponentOneDriftsTowardsTheSquareRoot) {
  // With ρ = d the relaxed vertex density drifts towards √(d_A/d_B) (ALGORITHM.md §9): the
  // default exponent 2 keeps clearly more of the ratio.
  const TriangleMesh plane = shapes::disk_with_holes(0, 40);
  double kept[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k) {
    RemeshOptions options;
    options.target_vertices = 3000;
    options.density_exponent = k == 0 ? 1.0 : 2.0;
    options.density.mode = DensityMode::user;
    for (const Vec3& p : plane.positions) options.density.values.push_back(p.x < -1e-9 ? 1.0 : 4.0);
    const RemeshResult r = remesh(plane, options);
    kept[k] = static_cast<double>(count_in(r.mesh, 0.08, 0.42, -0.42, 0.42)) /
              static_cast<double>(count_in(r.mesh, -0.42, -0.08, -0.42, 0.42));
  }
  EXPECT_LT(kept[0], kept[1] - 0.2);  // measured 3.46 and 3.88
}

TEST(AdaptiveRemesh, CurvatureDensityWithoutFeatures) {
  const TriangleMesh torus = shapes::uv_torus(1.0, 0.25, 90, 30);
  RemeshOptions options;
  options.target_vertices = 2500;
  options.density.mode = DensityMode::curvature;
  const RemeshResult r = remesh(torus, options);
  expect_guarantees(torus, r, 2500);
  EXPECT_EQ(r.density.mode, DensityMode::curvature);
  EXPECT_GT(r.density.ratio(), 1.2);  // the inner equator bends more (K < 0, |H| larger)
  EXPECT_EQ(r.resample.backbones, 0u);
  // More vertices on the inner half (distance to the axis < R) than on the outer half, which
  // has more area: uniform remeshing would put ~ (R − 2r/π)/(R + 2r/π) ≈ 0.73 as many inside.
  std::size_t inner = 0;
  for (const Vec3& p : r.mesh.positions) inner += std::hypot(p.x, p.y) < 1.0 ? 1 : 0;
  EXPECT_GT(static_cast<double>(inner) / static_cast<double>(2500 - inner), 0.8);
  const AngleStats angles = compute_angle_stats(r.mesh);
  EXPECT_GT(angles.avg_min_angle_deg, 50.0);
  EXPECT_GT(angles.min_angle_deg, 25.0);
}

TEST(AdaptiveRemesh, CurvatureDensityWithFeatures) {
  const TriangleMesh cylinder = shapes::capped_cylinder(1.0, 3.0, 64, 24);
  for (double features : {-1.0, 40.0}) {
    RemeshOptions options;
    options.target_vertices = 1800;
    options.feature_angle_deg = features;
    options.density.mode = DensityMode::curvature;
    const RemeshResult r = remesh(cylinder, options);
    expect_guarantees(cylinder, r, 1800);
    if (features > 0.0) {
      EXPECT_EQ(r.resample.backbones, 2u);  // the two rims
      EXPECT_GT(r.feature_vertices, 0u);
    }
    // Vertices crowd towards the rims (the creases are the most curved): the bands next to the
    // rims hold more vertices than an equally wide band around the middle of the side.
    std::size_t near_rims = 0, middle = 0;
    for (const Vec3& p : r.mesh.positions) {
      if (std::hypot(p.x, p.y) < 0.99 || std::abs(p.z) > 1.5 - 1e-9) continue;  // the side only
      if (std::abs(p.z) > 1.5 - 0.375) ++near_rims;
      if (std::abs(p.z) < 0.375) ++middle;
    }
    EXPECT_GT(near_rims, 2 * middle) << "features " << features;
  }
}

TEST(AdaptiveRemesh, BadUserDensityIsAnError) {
  const TriangleMesh sphere = shapes::icosphere(2);
  RemeshOptions options;
  options.target_vertices = 100;
  options.input_name = "sphere.off";
  options.density.mode = DensityMode::user;
  options.density.values.assign(sphere.num_vertices() - 1, 1.0);
  options.density.values_name = "the density file d.txt";
  try {
    remesh(sphere, options);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(
        std::string(e.what()).find("sphere.off: the density file d.txt has 161 values for the 162 vertices"),
        std::string::npos)
        << e.what();
  }
  options.density.values.assign(sphere.num_vertices(), 1.0);
  options.density.values[17] = 0.0;
  try {
    remesh(sphere, options);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 17"), std::string::npos) << e.what();
  }
  options.density.mode = DensityMode::curvature;
  options.density.contrast = -1.0;
  EXPECT_THROW(remesh(sphere, options), InvalidOptions);
}

TEST(AdaptiveRemesh, UniformModeIsTheDefault) {
  const TriangleMesh sphere = shapes::icosphere(3);
  RemeshOptions options;
  options.target_vertices = 500;
  const RemeshResult r = remesh(sphere, options);
  EXPECT_EQ(r.density.mode, DensityMode::uniform);
  EXPECT_EQ(r.density.min, 1.0);
  EXPECT_EQ(r.density.max, 1.0);
}

}  // namespace
}  // namespace isoremesh
