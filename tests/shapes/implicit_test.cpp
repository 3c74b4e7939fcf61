// Marching tetrahedra and the implicit shapes: manifold, oriented and non-degenerate output even
// with samples exactly on the surface; the requested genus; the bumpy torus's size, genus and
// determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "shapes/mesh_checks.h"

namespace isoremesh {
namespace {

using test::analyze;

TEST(MarchingTetrahedra, SphereIsClosedOrientedAndClose) {
  const int resolution = 24;
  const Vec3 lo{-1.3, -1.3, -1.3};
  const TriangleMesh mesh =
      shapes::marching_tetrahedra([](const Vec3& p) { return norm(p) - 1.0; }, lo, -lo, resolution);
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(t.components, 1U);
  EXPECT_EQ(t.boundary_edges, 0U);
  EXPECT_EQ(t.euler, 2);
  EXPECT_NEAR(t.signed_volume, 4.0 / 3.0 * std::numbers::pi, 0.03 * t.signed_volume);
  const double h = 2.6 / resolution;
  for (const Vec3& p : mesh.positions) EXPECT_NEAR(norm(p), 1.0, 0.05 * h);
  EXPECT_GT(t.min_area, 1e-6 * t.mean_area);
}

TEST(MarchingTetrahedra, OrientationFollowsTheSign) {
  const Vec3 lo{-1.3, -1.3, -1.3};
  const TriangleMesh mesh =
      shapes::marching_tetrahedra([](const Vec3& p) { return 1.0 - norm(p); }, lo, -lo, 12);
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_LT(t.signed_volume, 0.0);  // "outside" is now the ball
}

TEST(MarchingTetrahedra, SamplesExactlyOnTheSurfaceStayManifold) {
  // The box |x|∞ = 0.5 passes through grid points and along grid edges and faces.
  const Vec3 lo{-1, -1, -1};
  const auto box = [](const Vec3& p) {
    return std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) - 0.5;
  };
  for (int resolution : {4, 8, 13}) {
    const TriangleMesh mesh = shapes::marching_tetrahedra(box, lo, -lo, resolution);
    const auto t = analyze(mesh);
    EXPECT_EQ(t.problem, "") << "resolution = " << resolution;
    EXPECT_EQ(t.components, 1U);
    EXPECT_EQ(t.boundary_edges, 0U);
    EXPECT_EQ(t.euler, 2);
    EXPECT_GT(t.signed_volume, 0.0);
    EXPECT_GT(t.min_area, 1e-6 * t.mean_area);
  }
}

TEST(MarchingTetrahedra, DisjointBlobsAndOpenCuts) {
  const Vec3 lo{-2, -1, -1};
  const auto two_balls = [](const Vec3& p) {
    return std::min(norm(p - Vec3{-1, 0, 0}), norm(p - Vec3{1, 0, 0})) - 0.6;
  };
  const auto t = analyze(shapes::marching_tetrahedra(two_balls, lo, -lo, 30));
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(t.components, 2U);
  EXPECT_EQ(t.euler, 4);
  // A ball cut by the box: an open surface with one boundary loop.
  const auto cut = analyze(shapes::marching_tetrahedra([](const Vec3& p) { return norm(p) - 1.0; },
                                                       Vec3{-1.2, -1.2, 0.3}, Vec3{1.2, 1.2, 1.2}, 20));
  EXPECT_EQ(cut.problem, "");
  EXPECT_EQ(cut.boundary_loops, 1U);
  EXPECT_EQ(cut.euler, 1);
}

TEST(MarchingTetrahedra, RejectsBadInput) {
  const auto f = [](const Vec3& p) { return norm(p) - 1.0; };
  EXPECT_THROW(shapes::marching_tetrahedra(f, Vec3{1, 1, 1}, Vec3{0, 0, 0}, 10), InvalidOptions);
  EXPECT_THROW(shapes::marching_tetrahedra(f, Vec3{-1, -1, -1}, Vec3{1, 1, 1}, 0), InvalidOptions);
  EXPECT_THROW(shapes::marching_tetrahedra([](const Vec3&) { return std::nan(""); }, Vec3{-1, -1, -1},
                                           Vec3{1, 1, 1}, 4),
               InvalidInput);
}

TEST(GenusSurface, HasTheRequestedGenus) {
  for (int genus : {0, 1, 2, 3, 5}) {
    const TriangleMesh mesh = shapes::genus_surface(genus, 32);
    const auto t = analyze(mesh);
    EXPECT_EQ(t.problem, "") << "genus " << genus;
    EXPECT_EQ(t.components, 1U) << "genus " << genus;
    EXPECT_EQ(t.boundary_edges, 0U);
    EXPECT_EQ(t.genus(), genus);
    EXPECT_EQ(t.euler, 2 - 2 * genus);
    EXPECT_GT(t.signed_volume, 0.0);
    EXPECT_GT(t.min_area, 1e-6 * t.mean_area);
  }
  EXPECT_THROW(shapes::genus_surface(-1), InvalidOptions);
  EXPECT_THROW(shapes::genus_surface(3, 4), InvalidOptions);
}

TEST(BumpyTorus, GenusOneNearTheTargetSize) {
  const TriangleMesh mesh = shapes::bumpy_torus(50'000, 1);
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(t.components, 1U);
  EXPECT_EQ(t.boundary_edges, 0U);
  EXPECT_EQ(t.genus(), 1);
  EXPECT_GT(t.signed_volume, 0.0);
  EXPECT_GT(t.min_area, 1e-6 * t.mean_area);
  EXPECT_NEAR(static_cast<double>(mesh.num_vertices()), 50'000.0, 0.05 * 50'000.0);
}

TEST(BumpyTorus, SmallTargetsAndOtherSeedsStayGenusOne) {
  for (std::uint64_t seed = 2; seed <= 6; ++seed) {
    for (int target : {2000, 8000}) {
      const TriangleMesh mesh = shapes::bumpy_torus(target, seed);
      const auto t = analyze(mesh);
      EXPECT_EQ(t.problem, "") << "seed " << seed << ", target " << target;
      EXPECT_EQ(t.components, 1U) << "seed " << seed << ", target " << target;
      EXPECT_EQ(t.genus(), 1) << "seed " << seed << ", target " << target;
      EXPECT_NEAR(static_cast<double>(mesh.num_vertices()), target, 0.05 * target) << "seed " << seed;
    }
  }
  EXPECT_THROW(shapes::bumpy_torus(100, 1), InvalidOptions);
}

TEST(BumpyTorus, DeterministicForASeed) {
  const TriangleMesh a = shapes::bumpy_torus(20'000, 7);
  const TriangleMesh b = shapes::bumpy_torus(20'000, 7);
  const TriangleMesh c = shapes::bumpy_torus(20'000, 8);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_TRUE(a.positions == b.positions);
  EXPECT_FALSE(a.positions == c.positions);
  // The bumps are real: radial distances from the tube's core spread well beyond a smooth torus.
  double lowest = 1e300;
  double highest = 0.0;
  for (const Vec3& p : a.positions) {
    const double tube = std::hypot(std::hypot(p.x, p.y) - 1.0, p.z);
    lowest = std::min(lowest, tube);
    highest = std::max(highest, tube);
  }
  EXPECT_GT(highest - lowest, 0.08);
}

}  // namespace
}  // namespace isoremesh
