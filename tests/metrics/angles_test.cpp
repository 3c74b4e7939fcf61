// Tests of the triangle-quality metrics (§12): Min∠, Avg∠, the <30° share and valences.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "isoremesh/metrics.h"
#include "metrics/test_shapes.h"

namespace isoremesh {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

TEST(TriangleAngles, EquilateralIsSixtyDegrees) {
  const auto a = triangle_angles({0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0});
  for (const double x : a) EXPECT_NEAR(x * kDeg, 60.0, 1e-12);
}

TEST(TriangleAngles, RightIsoscelesIs45_45_90) {
  const auto a = triangle_angles({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_NEAR(a[0] * kDeg, 90.0, 1e-12);
  EXPECT_NEAR(a[1] * kDeg, 45.0, 1e-12);
  EXPECT_NEAR(a[2] * kDeg, 45.0, 1e-12);
}

TEST(TriangleAngles, SumToPiAndAccurateForSlivers) {
  Rng rng(7);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 a = test::random_point(rng, -1, 1), b = test::random_point(rng, -1, 1),
               c = test::random_point(rng, -1, 1);
    const auto x = triangle_angles(a, b, c);
    EXPECT_NEAR(x[0] + x[1] + x[2], std::numbers::pi, 1e-9);
  }
  // A needle with a 1e-9 rad angle: acos of a dot product would lose it entirely.
  const double eps = 1e-9;
  const auto x = triangle_angles({0, 0, 0}, {1, 0, 0}, {1, std::tan(eps), 0});
  EXPECT_NEAR(x[0], eps, 1e-18);
}

TEST(AngleStats, EquilateralAndRightTriangles) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}, {3, 0, 0}, {4, 0, 0}, {3, 1, 0}};
  m.faces = {{0, 1, 2}, {3, 4, 5}};
  const AngleStats s = compute_angle_stats(m);
  EXPECT_EQ(s.measured_faces, 2U);
  EXPECT_NEAR(s.min_angle_deg, 45.0, 1e-9);
  EXPECT_NEAR(s.max_angle_deg, 90.0, 1e-9);
  EXPECT_NEAR(s.avg_min_angle_deg, (60.0 + 45.0) / 2, 1e-9);  // unweighted mean of per-triangle minima
  EXPECT_EQ(s.share_min_below_30, 0.0);
}

TEST(AngleStats, ShareBelowThirtyCountsTriangles) {
  // One 20°-ish triangle among three equilateral ones, all of different sizes (no area weighting).
  TriangleMesh m;
  const double h = std::sqrt(3.0) / 2;
  for (int k = 0; k < 3; ++k) {
    const double s = 1.0 + k;
    const auto b = static_cast<Index>(m.positions.size());
    m.positions.insert(m.positions.end(),
                       {{10.0 * k, 0, 0}, {10.0 * k + s, 0, 0}, {10.0 * k + s / 2, s * h, 0}});
    m.faces.push_back({b, b + 1, b + 2});
  }
  const auto b = static_cast<Index>(m.positions.size());
  m.positions.insert(m.positions.end(), {{0, 50, 0}, {100, 50, 0}, {50, 50 + 50 * std::tan(20.0 / kDeg), 0}});
  m.faces.push_back({b, b + 1, b + 2});
  const AngleStats s = compute_angle_stats(m);
  EXPECT_NEAR(s.min_angle_deg, 20.0, 1e-9);
  EXPECT_NEAR(s.share_min_below_30, 0.25, 1e-15);
  EXPECT_NEAR(s.share_min_below_10, 0.0, 1e-15);
  EXPECT_NEAR(s.avg_min_angle_deg, (3 * 60.0 + 20.0) / 4, 1e-9);
}

TEST(AngleStats, ValenceHistogramOfTorusGridIsAllSix) {
  const TriangleMesh t = test::torus(3.0, 1.0, 12, 8);
  const AngleStats s = compute_angle_stats(t);
  ASSERT_EQ(s.valence_histogram.size(), 1U);
  EXPECT_EQ(s.valence_histogram.at(6), t.num_vertices());
  EXPECT_EQ(s.share_valence_6, 1.0);
}

TEST(AngleStats, ValenceOfIcosphereAndUnreferencedVertices) {
  TriangleMesh m = test::icosphere(1.0, 2);
  const std::size_t n = m.num_vertices();
  m.positions.push_back({5, 5, 5});  // unreferenced: not in the histogram
  const AngleStats s = compute_angle_stats(m);
  EXPECT_EQ(s.valence_histogram.at(5), 12U);  // the icosahedron's corners
  EXPECT_EQ(s.valence_histogram.at(6), n - 12);
  EXPECT_EQ(s.valence_histogram.size(), 2U);
  EXPECT_NEAR(s.share_valence_6, double(n - 12) / double(n), 1e-15);
}

TEST(AngleStats, BrokenMeshesDoNotThrowAndSkipBadFaces) {
  TriangleMesh m = test::tetrahedron();
  m.faces.push_back({0, 1, 99});  // out of range
  m.positions.push_back({std::nan(""), 0, 0});
  m.faces.push_back({0, 1, 4});  // non-finite corner
  m.faces.push_back({0, 0, 1});  // repeated index: angle 0
  AngleStats s;
  ASSERT_NO_THROW(s = compute_angle_stats(m));
  EXPECT_EQ(s.skipped_faces, 2U);
  EXPECT_EQ(s.measured_faces, 5U);
  EXPECT_EQ(s.min_angle_deg, 0.0);

  const AngleStats empty = compute_angle_stats(TriangleMesh{});
  EXPECT_EQ(empty.measured_faces, 0U);
  EXPECT_TRUE(std::isnan(empty.avg_min_angle_deg));
  EXPECT_TRUE(empty.valence_histogram.empty());
}

}  // namespace
}  // namespace isoremesh
