// Tests of the exact point-to-triangle distance (every Voronoi region, degenerate triangles) and
// of TriangleBvh against brute force on random triangle soups.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "isoremesh/metrics.h"
#include "metrics/test_shapes.h"

namespace isoremesh {
namespace {

Vec3 segment_closest(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = squared_norm(d);
  if (l2 == 0.0) return a;
  return a + std::clamp(dot(p - a, d) / l2, 0.0, 1.0) * d;
}

// Independent reference: the plane projection if it falls inside, else the best of the sides.
// Returns the closest point and which feature it lies on: 0 face, 1 edge, 2 vertex.
std::pair<Vec3, int> brute_closest(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - a, n = cross(e0, e1);
  const double n2 = squared_norm(n);
  if (n2 > 1e-24 * std::pow(std::max({squared_norm(e0), squared_norm(e1), squared_norm(c - b)}), 2)) {
    const Vec3 q = p - (dot(p - a, n) / n2) * n;
    // Barycentrics by areas of the sub-triangles, signed along n.
    const double wa = dot(cross(b - q, c - q), n) / n2;
    const double wb = dot(cross(c - q, a - q), n) / n2;
    const double wc = 1.0 - wa - wb;
    if (wa >= 0 && wb >= 0 && wc >= 0) return {q, 0};
  }
  Vec3 best = segment_closest(p, a, b);
  for (const Vec3& q : {segment_closest(p, b, c), segment_closest(p, c, a)})
    if (squared_norm(p - q) < squared_norm(p - best)) best = q;
  const double scale = std::sqrt(std::max({squared_norm(e0), squared_norm(e1)}));
  for (const Vec3& v : {a, b, c})
    if (distance(best, v) < 1e-9 * scale) return {best, 2};
  return {best, 1};
}

TEST(ClosestPointOnTriangle, MatchesBruteForceInAllVoronoiRegions) {
  Rng rng(42);
  int regions[3] = {0, 0, 0};
  for (int tri = 0; tri < 200; ++tri) {
    const Vec3 a = test::random_point(rng, -1, 1), b = test::random_point(rng, -1, 1),
               c = test::random_point(rng, -1, 1);
    const Vec3 n = normalized(cross(b - a, c - a));
    for (int k = 0; k < 100; ++k) {
      // Parameters in [-1, 2]^2 and an offset off the plane reach all seven regions.
      const double s = -1 + 3 * rng.uniform(), t = -1 + 3 * rng.uniform(), h = -1 + 2 * rng.uniform();
      const Vec3 p = a + s * (b - a) + t * (c - a) + h * n;
      const auto [expected, region] = brute_closest(p, a, b, c);
      ++regions[region];
      const Vec3 q = closest_point_on_triangle(p, a, b, c);
      EXPECT_NEAR(distance(p, q), distance(p, expected), 1e-12);
      EXPECT_LT(distance(q, expected), 1e-6);
    }
  }
  EXPECT_GT(regions[0], 1000);  // face
  EXPECT_GT(regions[1], 1000);  // edges
  EXPECT_GT(regions[2], 1000);  // vertices
}

TEST(ClosestPointOnTriangle, ExactOnSimpleCases) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  EXPECT_EQ(closest_point_on_triangle({0.25, 0.25, 3}, a, b, c), (Vec3{0.25, 0.25, 0}));
  EXPECT_EQ(closest_point_on_triangle({-1, -1, 0}, a, b, c), a);
  EXPECT_EQ(closest_point_on_triangle({2, -1, 1}, a, b, c), b);
  EXPECT_EQ(closest_point_on_triangle({-0.5, 3, 0}, a, b, c), c);
  EXPECT_EQ(closest_point_on_triangle({0.5, -2, 0}, a, b, c), (Vec3{0.5, 0, 0}));
  const Vec3 q = closest_point_on_triangle({1, 1, 0}, a, b, c);
  EXPECT_NEAR(q.x, 0.5, 1e-15);
  EXPECT_NEAR(q.y, 0.5, 1e-15);
}

TEST(ClosestPointOnTriangle, DegenerateTriangles) {
  Rng rng(3);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 a = test::random_point(rng, -1, 1), b = test::random_point(rng, -1, 1);
    const Vec3 c = a + rng.uniform() * (b - a);  // collinear
    const Vec3 p = test::random_point(rng, -2, 2);
    const Vec3 q = closest_point_on_triangle(p, a, b, c);
    EXPECT_TRUE(is_finite(q));
    EXPECT_NEAR(distance(p, q), distance(p, segment_closest(p, a, b)), 1e-12);
    const Vec3 r = closest_point_on_triangle(p, a, a, a);  // a point
    EXPECT_EQ(r, a);
    const Vec3 s = closest_point_on_triangle(p, a, b, b);  // a segment, repeated corner
    EXPECT_NEAR(distance(p, s), distance(p, segment_closest(p, a, b)), 1e-12);
  }
}

double brute_distance(const TriangleMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Triangle& t : m.faces)
    best = std::min(best, distance(p, closest_point_on_triangle(p, m.positions[t[0]], m.positions[t[1]],
                                                                m.positions[t[2]])));
  return best;
}

TEST(TriangleBvh, ClosestMatchesBruteForceOnRandomSoups) {
  Rng rng(11);
  for (const auto& [n, size] : {std::pair{1, 0.3}, {7, 0.2}, {300, 0.1}, {2000, 0.02}}) {
    const TriangleMesh m = test::random_soup(rng, std::size_t(n), size);
    const TriangleBvh bvh(m);
    ASSERT_EQ(bvh.num_triangles(), std::size_t(n));
    Index hint = 0;
    for (int k = 0; k < 500; ++k) {
      const Vec3 p = test::random_point(rng, -0.5, 1.5);
      const double expected = brute_distance(m, p);
      const TriangleBvh::Hit hit = bvh.closest(p);
      ASSERT_LT(hit.face, m.num_faces());
      EXPECT_DOUBLE_EQ(hit.distance, expected);
      EXPECT_NEAR(distance(p, hit.point), hit.distance, 1e-14);
      const Triangle& t = m.faces[hit.face];
      EXPECT_NEAR(distance(hit.point, closest_point_on_triangle(hit.point, m.positions[t[0]],
                                                                m.positions[t[1]], m.positions[t[2]])),
                  0.0, 1e-14);
      const TriangleBvh::Hit hinted = bvh.closest(p, hint);  // a wrong hint must not matter
      EXPECT_DOUBLE_EQ(hinted.distance, expected);
      hint = Index(rng.below(m.num_faces() + 3));  // sometimes out of range
      const TriangleBvh::Hit near = bvh.closest_within(p, expected * 1.01);
      EXPECT_DOUBLE_EQ(near.distance, expected);
      const TriangleBvh::Hit none = bvh.closest_within(p, expected * 0.99);
      EXPECT_EQ(none.face, kInvalidIndex);
    }
  }
}

TEST(TriangleBvh, ConcurrentBuildGivesTheSameTree) {
  // Large enough for the subtrees to be built concurrently: every answer, including which of
  // equally near faces is reported and the hinted walk, is the serial build's.
  Rng rng(17);
  const TriangleMesh m = test::random_soup(rng, 20000, 0.02);
  const TriangleBvh serial(m, 1);
  for (const int threads : {2, 0}) {
    const TriangleBvh concurrent(m, threads);
    ASSERT_EQ(concurrent.num_triangles(), serial.num_triangles());
    Index hint = 0;
    for (int k = 0; k < 2000; ++k) {
      const Vec3 p = test::random_point(rng, -0.5, 1.5);
      const TriangleBvh::Hit a = serial.closest(p, hint);
      const TriangleBvh::Hit b = concurrent.closest(p, hint);
      EXPECT_EQ(a.face, b.face);
      EXPECT_EQ(a.distance, b.distance);
      EXPECT_EQ(a.point, b.point);
      hint = a.face;
    }
  }
}

TEST(TriangleBvh, RefitAnswersLikeANewBuild) {
  // Corners moved and faces given other corners (as by edge flips): the refitted tree's
  // distances are exact.
  Rng rng(23);
  TriangleMesh m = test::random_soup(rng, 3000, 0.03);
  TriangleBvh bvh(m);
  for (int round = 0; round < 3; ++round) {
    for (Vec3& p : m.positions) p += 0.05 * test::random_point(rng, -1.0, 1.0);
    for (std::size_t f = 0; f + 1 < m.faces.size(); f += 7) std::swap(m.faces[f][1], m.faces[f + 1][2]);
    bvh.refit(m);
    const TriangleBvh fresh(m);
    Index hint = 0;
    for (int k = 0; k < 300; ++k) {
      const Vec3 p = test::random_point(rng, -0.5, 1.5);
      const double expected = brute_distance(m, p);
      const TriangleBvh::Hit hit = bvh.closest(p, hint);
      EXPECT_DOUBLE_EQ(hit.distance, expected);
      EXPECT_DOUBLE_EQ(fresh.closest(p).distance, expected);
      const Triangle& t = m.faces[hit.face];
      EXPECT_NEAR(distance(hit.point, closest_point_on_triangle(hit.point, m.positions[t[0]],
                                                                m.positions[t[1]], m.positions[t[2]])),
                  0.0, 1e-14);
      hint = hit.face;
    }
  }
}

TEST(TriangleBvh, RefitRejectsOtherFaces) {
  TriangleMesh m = test::tetrahedron();
  TriangleBvh bvh(m);
  TriangleMesh more = m;
  more.faces.push_back(m.faces.front());
  EXPECT_THROW(bvh.refit(more), std::invalid_argument);
  TriangleMesh broken = m;
  broken.faces[2] = {0, 1, 99};  // no longer usable
  EXPECT_THROW(bvh.refit(broken), std::invalid_argument);
  EXPECT_NO_THROW(bvh.refit(m));
  EXPECT_NEAR(bvh.closest({0.2, 0.2, -1}).distance, 1.0, 1e-15);
}

TEST(TriangleBvh, SphereDistances) {
  const double r = 2.0;
  const TriangleMesh sphere = test::icosphere(r, 4);
  const TriangleBvh bvh(sphere);
  Rng rng(5);
  // The icosphere's faces lie inside the sphere by at most its sagitta.
  const double sagitta = 0.01 * r;
  for (int k = 0; k < 1000; ++k) {
    const Vec3 p = test::random_point(rng, -4, 4);
    const TriangleBvh::Hit hit = bvh.closest(p);
    EXPECT_NEAR(hit.distance, std::abs(norm(p) - r), sagitta);
    EXPECT_NEAR(hit.distance, brute_distance(sphere, p), 1e-12);
  }
}

TEST(TriangleBvh, SkipsBrokenFacesAndHandlesEmpty) {
  TriangleMesh m = test::tetrahedron();
  m.positions.push_back({std::nan(""), 0, 0});
  m.faces.push_back({0, 1, 4});   // non-finite corner
  m.faces.push_back({0, 1, 77});  // out of range
  const TriangleBvh bvh(m);
  EXPECT_EQ(bvh.num_triangles(), 4U);
  const TriangleBvh::Hit hit = bvh.closest({0.2, 0.2, -1});
  EXPECT_NEAR(hit.distance, 1.0, 1e-15);
  EXPECT_EQ(hit.face, 0U);

  const TriangleBvh empty(TriangleMesh{});
  EXPECT_TRUE(empty.empty());
  const TriangleBvh::Hit miss = empty.closest({0, 0, 0});
  EXPECT_EQ(miss.face, kInvalidIndex);
  EXPECT_TRUE(std::isinf(miss.distance));
  EXPECT_EQ(empty.closest({0, 0, 0}, 3).face, kInvalidIndex);
}

TEST(TriangleBvh, ManyCoincidentCentroids) {
  // Identical triangles: the median split must still terminate and answer correctly.
  TriangleMesh m;
  for (Index k = 0; k < 100; ++k) {
    m.positions.insert(m.positions.end(), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    m.faces.push_back({3 * k, 3 * k + 1, 3 * k + 2});
  }
  const TriangleBvh bvh(m);
  EXPECT_NEAR(bvh.closest({0.1, 0.1, 0.5}).distance, 0.5, 1e-15);
}

}  // namespace
}  // namespace isoremesh
