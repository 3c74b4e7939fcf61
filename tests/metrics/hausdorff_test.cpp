// Tests of the Metro-style surface distance (§12): H(M, M) = 0, concentric spheres give the radius
// gap, known one-sided distances, thread-count independence, Metro's enlarged diagonal.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "isoremesh/metrics.h"
#include "metrics/test_shapes.h"

namespace isoremesh {
namespace {

TEST(SurfaceDistance, MeshToItselfIsZero) {
  for (const TriangleMesh& m : {test::icosphere(1.5, 3), test::torus(3, 1, 30, 20), test::grid(7)}) {
    const DistanceStats d = surface_distance(m, m);
    EXPECT_LT(d.hausdorff, 1e-12 * d.diagonal);
    EXPECT_LT(d.mean, 1e-13 * d.diagonal);
    EXPECT_LT(d.rms, 1e-13 * d.diagonal);
    EXPECT_GT(d.forward_samples, 10 * m.num_faces());
    // Both sides are sampled alike (up to the random rounding on small elements).
    EXPECT_NEAR(double(d.forward_samples), double(d.backward_samples), 0.01 * double(d.forward_samples));
  }
}

TEST(SurfaceDistance, ConcentricSpheresGiveTheRadiusGap) {
  const double r1 = 1.0, r2 = 1.25;
  const TriangleMesh inner = test::icosphere(r1, 4, {0.3, -0.2, 0.1});
  const TriangleMesh outer = test::icosphere(r2, 3, {0.3, -0.2, 0.1});
  const DistanceStats d = surface_distance(inner, outer);
  const double gap = r2 - r1;
  EXPECT_NEAR(d.hausdorff, gap, 0.03 * gap);
  EXPECT_NEAR(d.forward_max, gap, 0.03 * gap);
  EXPECT_NEAR(d.backward_max, gap, 0.03 * gap);
  EXPECT_NEAR(d.mean, gap, 0.03 * gap);
  EXPECT_NEAR(d.rms, gap, 0.03 * gap);
  EXPECT_LE(d.mean, d.rms);
  EXPECT_LE(d.rms, d.hausdorff);
  EXPECT_NEAR(d.diagonal, 2 * r2 * std::sqrt(3.0), 0.05 * r2);  // the reference's (outer) box
  EXPECT_NEAR(d.relative_hausdorff, d.hausdorff / d.diagonal, 1e-15);
}

TEST(SurfaceDistance, OffsetPlaneIsExact) {
  const TriangleMesh a = test::grid(6);
  TriangleMesh b = test::grid(9);
  for (auto& p : b.positions) p.z += 0.125;
  const DistanceStats d = surface_distance(a, b);
  EXPECT_NEAR(d.hausdorff, 0.125, 1e-14);
  EXPECT_NEAR(d.forward_max, 0.125, 1e-14);
  EXPECT_NEAR(d.backward_max, 0.125, 1e-14);
  EXPECT_NEAR(d.mean, 0.125, 1e-14);
  EXPECT_NEAR(d.rms, 0.125, 1e-14);
}

TEST(SurfaceDistance, OneSidedDistancesDiffer) {
  // A half square against the whole square: every point of the half lies on the whole, while the
  // far edge of the whole is 0.5 away from the half. The mean over the whole is 1/8: half the
  // area at distance 0, the other half at a linearly growing distance with mean 1/4.
  const TriangleMesh whole = test::grid(8);
  TriangleMesh half = test::grid(8);
  for (auto& p : half.positions) p.x *= 0.5;
  const DistanceStats d = surface_distance(half, whole);
  EXPECT_LT(d.forward_max, 1e-14);
  EXPECT_NEAR(d.backward_max, 0.5, 1e-12);  // the vertex samples at x = 1 hit it exactly
  EXPECT_NEAR(d.hausdorff, 0.5, 1e-12);
  EXPECT_NEAR(d.backward_mean, 0.125, 0.002);
  EXPECT_NEAR(d.backward_rms, std::sqrt(0.5 * 0.25 * 0.25 * 4.0 / 3.0),
              0.002);  // sqrt(1/2 * E[x^2]), x ~ U(0, 0.5)
  EXPECT_NEAR(d.forward_mean, 0.0, 1e-14);
  // Swapping the arguments swaps the sides.
  const DistanceStats s = surface_distance(whole, half);
  EXPECT_EQ(s.forward_max, d.backward_max);
  EXPECT_EQ(s.backward_max, d.forward_max);
  EXPECT_EQ(s.hausdorff, d.hausdorff);
}

TEST(SurfaceDistance, TentAgainstItsBase) {
  // A tent (two planes z = 0.6 x and z = 0.6 (1 - x) meeting at a ridge of height 0.3) over the
  // unit square: the ridge is 0.3 from the square; the square's midline is 0.3 / sqrt(1.36) from
  // the tent's planes (its feet fall inside the faces).
  TriangleMesh tent;
  tent.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0, 0.3}, {0.5, 1, 0.3}};
  tent.faces = {{0, 4, 5}, {0, 5, 3}, {4, 1, 2}, {4, 2, 5}};
  const DistanceStats d = surface_distance(tent, test::grid(4));
  EXPECT_NEAR(d.forward_max, 0.3, 1e-14);
  EXPECT_NEAR(d.backward_max, 0.3 / std::sqrt(1.36), 1e-12);
  // Mean over the tent of its height: 0.15 (height is linear across each face, slanted area
  // weighs every height equally).
  EXPECT_NEAR(d.forward_mean, 0.15, 0.002);
}

TEST(SurfaceDistance, IndependentOfThreadCountAndDeterministic) {
  const TriangleMesh a = test::icosphere(1.0, 4);
  const TriangleMesh b = test::torus(0.7, 0.35, 60, 30);
  DistanceOptions one;
  one.threads = 1;
  DistanceOptions two;
  two.threads = 2;
  const DistanceStats x = surface_distance(a, b, one);
  const DistanceStats y = surface_distance(a, b, two);
  const DistanceStats z = surface_distance(a, b);
  for (const DistanceStats* s : {&y, &z}) {
    EXPECT_EQ(x.hausdorff, s->hausdorff);
    EXPECT_EQ(x.forward_max, s->forward_max);
    EXPECT_EQ(x.backward_max, s->backward_max);
    EXPECT_EQ(x.mean, s->mean);  // fixed chunks reduced in order: bit-identical sums
    EXPECT_EQ(x.rms, s->rms);
    EXPECT_EQ(x.forward_samples, s->forward_samples);
  }
  DistanceOptions other_seed;
  other_seed.seed = 99;
  const DistanceStats w = surface_distance(a, b, other_seed);
  EXPECT_NEAR(w.hausdorff, x.hausdorff, 0.02 * x.hausdorff);
  EXPECT_NEAR(w.mean, x.mean, 0.01 * x.mean);
}

TEST(SurfaceDistance, SampleBudgetFollowsTheFactor) {
  const TriangleMesh a = test::icosphere(1.0, 3);  // 1280 faces
  const TriangleMesh b = test::icosphere(1.0, 4);  // 5120 faces
  DistanceOptions o;
  o.samples_per_face_factor = 10.0;
  const DistanceStats d = surface_distance(a, b, o);
  // Face samples ~ 10 * 5120, edge samples ~ a tenth of that, plus the vertices.
  const double expected_a = 1.1 * 10.0 * 5120 + double(a.num_vertices());
  const double expected_b = 1.1 * 10.0 * 5120 + double(b.num_vertices());
  EXPECT_NEAR(double(d.forward_samples), expected_a, 0.1 * expected_a);
  EXPECT_NEAR(double(d.backward_samples), expected_b, 0.1 * expected_b);
  o.samples_per_face_factor = 1.0;
  const DistanceStats coarse = surface_distance(a, b, o);
  EXPECT_LT(coarse.forward_samples, d.forward_samples / 5);
}

TEST(SurfaceDistance, MetroDiagonalIsTheEnlargedUnionBox) {
  const TriangleMesh cube = test::cube();
  TriangleMesh shifted = test::cube();
  for (auto& p : shifted.positions) p.x += 1.0;  // union box 2 x 1 x 1
  const DistanceStats d = surface_distance(shifted, cube);
  EXPECT_NEAR(d.diagonal, std::sqrt(3.0), 1e-15);
  const double union_diag = std::sqrt(6.0);
  const double m = 2 * 0.02 * union_diag;
  EXPECT_NEAR(d.metro_diagonal, std::sqrt((2 + m) * (2 + m) + 2 * (1 + m) * (1 + m)), 1e-14);
  EXPECT_NEAR(d.metro_relative_hausdorff, d.hausdorff / d.metro_diagonal, 1e-15);
  EXPECT_NEAR(d.hausdorff, 1.0, 1e-14);  // the far faces are a unit apart
}

TEST(SurfaceDistance, EmptyAndBrokenMeshes) {
  const TriangleMesh t = test::tetrahedron();
  const DistanceStats e = surface_distance(TriangleMesh{}, t);
  EXPECT_TRUE(std::isinf(e.hausdorff));
  EXPECT_TRUE(std::isinf(surface_distance(t, TriangleMesh{}).hausdorff));
  const DistanceStats none = surface_distance(TriangleMesh{}, TriangleMesh{});
  EXPECT_EQ(none.hausdorff, 0.0);

  TriangleMesh broken = test::tetrahedron();
  broken.positions.push_back({std::nan(""), 1, 1});
  broken.positions.push_back({100, 100, 100});  // unreferenced: not in any box
  broken.faces.push_back({0, 1, 4});            // non-finite corner: ignored
  broken.faces.push_back({0, 1, 12});           // out of range: ignored
  broken.faces.push_back({2, 2, 3});            // repeated index: a segment, harmless
  DistanceStats b;
  ASSERT_NO_THROW(b = surface_distance(broken, t));
  EXPECT_LT(b.hausdorff, 1e-12);
  EXPECT_NEAR(b.metro_diagonal, std::sqrt(3.0) * (1 + 0.04 * std::sqrt(3.0)), 1e-12);
}

// Speed is measured by bench/, not here (timed unit tests fail on busy machines); this checks the
// horse-sized case for correctness only.
TEST(SurfaceDistance, HorseSizedMeshes) {
  const TriangleMesh a = test::torus(3.0, 1.0, 350, 140);  // ~98k faces, horse-sized
  const TriangleMesh b = test::torus(3.0, 1.02, 110, 55);  // ~12k faces
  const DistanceStats d = surface_distance(b, a);
  EXPECT_NEAR(d.hausdorff, 0.02, 0.01);
  EXPECT_GT(d.forward_samples, 100000u);
  EXPECT_GT(d.backward_samples, 100000u);
}

}  // namespace
}  // namespace isoremesh
