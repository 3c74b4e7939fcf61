// Flat open shapes: boundary loops, Euler characteristic, upward normals, area, and that the
// skinny plane really is skinny.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "shapes/mesh_checks.h"

namespace isoremesh {
namespace {

using test::analyze;

// Each face's doubled signed area seen from +z; all must be positive.
double min_signed_area_z(const TriangleMesh& mesh) {
  double lowest = 1e300;
  for (const Triangle& f : mesh.faces) {
    const Vec3& p0 = mesh.positions[f[0]];
    lowest = std::min(lowest, cross(mesh.positions[f[1]] - p0, mesh.positions[f[2]] - p0).z);
  }
  return lowest;
}

double total_area(const TriangleMesh& mesh) {
  double sum = 0.0;
  for (const Triangle& f : mesh.faces) {
    const Vec3& p0 = mesh.positions[f[0]];
    sum += 0.5 * norm(cross(mesh.positions[f[1]] - p0, mesh.positions[f[2]] - p0));
  }
  return sum;
}

TEST(DiskWithHoles, BoundaryLoopsAndEuler) {
  for (int holes : {0, 1, 3}) {
    const TriangleMesh mesh = shapes::disk_with_holes(holes, 12);
    const auto t = analyze(mesh);
    EXPECT_EQ(t.problem, "") << "holes = " << holes;
    EXPECT_EQ(t.components, 1U);
    EXPECT_EQ(t.boundary_loops, 1U + static_cast<std::size_t>(holes));
    EXPECT_EQ(t.euler, 1 - holes);  // χ = 2 - 2g - b with g = 0
    EXPECT_EQ(t.genus(), 0);
    EXPECT_GT(min_signed_area_z(mesh), 0.0);
    for (const Vec3& p : mesh.positions) EXPECT_EQ(p.z, 0.0);
    const double exact = std::max(holes, 1) - holes * std::numbers::pi * 0.25 * 0.25;
    EXPECT_NEAR(total_area(mesh), exact, 0.01 * exact) << "holes = " << holes;
    EXPECT_GT(t.min_area, 0.05 * t.mean_area);
  }
  EXPECT_THROW(shapes::disk_with_holes(-1), InvalidOptions);
  EXPECT_THROW(shapes::disk_with_holes(2, 3), InvalidOptions);
}

TEST(PlaneWithHole, RoundHoleInSquare) {
  const double size = 4.0;
  const double rho = 1.0;
  const TriangleMesh mesh = shapes::plane_with_hole(size, rho, 20);
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(t.boundary_loops, 2U);
  EXPECT_EQ(t.euler, 0);
  EXPECT_GT(min_signed_area_z(mesh), 0.0);
  double hole_vertices = 0;
  double outer_vertices = 0;
  for (const Vec3& p : mesh.positions) {
    const double r = std::hypot(p.x, p.y);
    EXPECT_GE(r, rho - 1e-12);
    EXPECT_LE(std::max(std::abs(p.x), std::abs(p.y)), 0.5 * size + 1e-12);
    hole_vertices += std::abs(r - rho) < 1e-12 ? 1 : 0;
    outer_vertices += std::abs(std::max(std::abs(p.x), std::abs(p.y)) - 0.5 * size) < 1e-12 ? 1 : 0;
  }
  EXPECT_EQ(hole_vertices, 80);
  EXPECT_EQ(outer_vertices, 80);
  const double exact = size * size - std::numbers::pi * rho * rho;
  EXPECT_NEAR(total_area(mesh), exact, 0.01 * exact);
  EXPECT_THROW(shapes::plane_with_hole(1.0, 0.5), InvalidOptions);
}

TEST(SkinnyPlane, FlatSquareOfNeedlesAndSlivers) {
  const int needles = 100;
  const TriangleMesh mesh = shapes::skinny_plane(needles, 2.0);
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(t.boundary_loops, 1U);
  EXPECT_EQ(t.euler, 1);
  EXPECT_GT(min_signed_area_z(mesh), 0.0);
  EXPECT_NEAR(total_area(mesh), 4.0, 1e-12);
  std::vector<int> valence(mesh.num_vertices(), 0);
  double worst_aspect = 0.0;
  for (const Triangle& f : mesh.faces) {
    double longest = 0.0;
    for (int i = 0; i < 3; ++i) {
      ++valence[f[std::size_t(i)]];
      longest = std::max(
          longest, distance(mesh.positions[f[std::size_t(i)]], mesh.positions[f[std::size_t((i + 1) % 3)]]));
    }
    const Vec3& p0 = mesh.positions[f[0]];
    const double area = 0.5 * norm(cross(mesh.positions[f[1]] - p0, mesh.positions[f[2]] - p0));
    worst_aspect = std::max(worst_aspect, longest * longest / (2.0 * area));  // longest edge / its height
  }
  // The fan apex touches needles + 2 faces (valence counted in faces), the needles are 50 : 1.
  EXPECT_EQ(*std::max_element(valence.begin(), valence.end()), needles + 2);
  EXPECT_GT(worst_aspect, needles / 2.0);
  EXPECT_THROW(shapes::skinny_plane(1), InvalidOptions);
}

}  // namespace
}  // namespace isoremesh
