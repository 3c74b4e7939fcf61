// Tests for the sample partitioning (ALGORITHM.md §5, §4 pitfall, §8.4 budget versus topology).
#include "resample/partition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "resample/resample_test_support.h"

namespace isoremesh {
namespace {

std::size_t sum(const std::vector<std::size_t>& v) {
  return std::accumulate(v.begin(), v.end(), std::size_t{0});
}

TriangleMesh scaled(TriangleMesh m, double s, const Vec3& offset) {
  for (Vec3& p : m.positions) p = s * p + offset;
  return m;
}

TEST(MinimumVertices, ClosedSurfacesFollowHeawoodWithTheGenusTwoException) {
  auto closed = [](std::size_t g) {
    ComponentTopology t;
    t.genus = g;
    t.vertices = 100;
    t.faces = 2 * (100 + 2 * g - 2);
    t.edges = 3 * t.faces / 2;
    return minimum_vertices(t);
  };
  EXPECT_EQ(closed(0), 4u);
  EXPECT_EQ(closed(1), 7u);
  EXPECT_EQ(closed(2), 10u);
  for (std::size_t g = 3; g < 40; ++g) {
    const auto expected =
        static_cast<std::size_t>(std::ceil((7.0 + std::sqrt(1.0 + 48.0 * double(g))) / 2.0));
    EXPECT_EQ(closed(g), expected) << "genus " << g;
  }
}

TEST(MinimumVertices, OpenSurfaces) {
  auto open = [](std::size_t g, std::size_t b) {
    ComponentTopology t;
    t.genus = g;
    t.boundary_loops = b;
    // Any V, E, F with χ = 2 - 2g - b.
    t.vertices = 1000;
    t.faces = 1000;
    const long long chi = 2 - 2 * static_cast<long long>(g) - static_cast<long long>(b);
    t.edges = static_cast<std::size_t>(2000 - chi);
    return minimum_vertices(t);
  };
  EXPECT_EQ(open(0, 1), 3u);  // a single triangle
  EXPECT_EQ(open(0, 2), 6u);  // an annulus between two triangles
  EXPECT_EQ(open(1, 1), 6u);  // the 7-vertex torus minus one vertex star
  EXPECT_EQ(open(0, 5), 15u);
  for (std::size_t g = 0; g < 6; ++g)
    for (std::size_t b = 1; b < 6; ++b) {
      EXPECT_GE(open(g, b), 3 * b);
      EXPECT_GE(open(g, b) + b, open(g, 0)) << "coning the holes must give a closed triangulation";
    }
}

TEST(PartitionBudget, TopologyOfProceduralShapes) {
  const ReferenceMesh sphere = ReferenceMesh::build(shapes::icosphere(2));
  const ComponentBudget b1 = partition_budget(sphere, 100);
  ASSERT_EQ(b1.num_components(), 1u);
  EXPECT_EQ(b1.topology[0].genus, 0u);
  EXPECT_EQ(b1.topology[0].boundary_loops, 0u);
  EXPECT_EQ(b1.topology[0].euler_characteristic(), 2);
  EXPECT_EQ(b1.minimum[0], 4u);

  const ReferenceMesh torus = ReferenceMesh::build(shapes::uv_torus(1.0, 0.3, 24, 12));
  const ComponentBudget b2 = partition_budget(torus, 100);
  EXPECT_EQ(b2.topology[0].genus, 1u);
  EXPECT_EQ(b2.minimum[0], 7u);

  const ReferenceMesh cylinder = ReferenceMesh::build(shapes::open_cylinder(1.0, 2.0, 16, 4));
  const ComponentBudget b3 = partition_budget(cylinder, 100);
  EXPECT_EQ(b3.topology[0].boundary_loops, 2u);
  EXPECT_EQ(b3.topology[0].genus, 0u);
  EXPECT_EQ(b3.minimum[0], 6u);

  const ReferenceMesh plate = ReferenceMesh::build(shapes::disk_with_holes(2, 8));
  const ComponentBudget b4 = partition_budget(plate, 100);
  EXPECT_EQ(b4.topology[0].boundary_loops, 3u);
  EXPECT_EQ(b4.minimum[0], 9u);

  const ReferenceMesh two = ReferenceMesh::build(shapes::genus_surface(2, 24));
  const ComponentBudget b5 = partition_budget(two, 100);
  EXPECT_EQ(b5.topology[0].genus, 2u);
  EXPECT_EQ(b5.minimum[0], 10u);
}

TEST(PartitionBudget, SumIsExactAndSharesFollowArea) {
  const ReferenceMesh R = ReferenceMesh::build(shapes::two_components());
  double total_area = 0.0;
  for (double a : R.face_areas) total_area += a;
  for (std::size_t S : {11u, 12u, 100u, 1001u, 123457u}) {
    const ComponentBudget b = partition_budget(R, S);
    ASSERT_EQ(b.num_components(), 2u);
    EXPECT_EQ(sum(b.samples), S);
    EXPECT_EQ(b.surface_samples, b.samples);  // no features by default
    bool lifted = false;                      // a component lifted to its minimum takes from the other
    for (std::size_t c = 0; c < 2; ++c) {
      EXPECT_GE(b.samples[c], b.minimum[c]);
      lifted = lifted || double(S) * b.surface_mass[c] / total_area < double(b.minimum[c]) + 1.0;
    }
    for (std::size_t c = 0; c < 2 && !lifted; ++c) {
      const double ideal = double(S) * b.surface_mass[c] / total_area;
      EXPECT_LT(std::abs(double(b.samples[c]) - ideal), 1.0) << "S=" << S << " component " << c;
    }
  }
  // Components are numbered by first face: the sphere comes first in two_components().
  EXPECT_EQ(partition_budget(R, 100).component_of_face.front(), 0u);
}

TEST(PartitionBudget, TinyComponentsAreLiftedToTheirMinimum) {
  // A big sphere with a tiny torus and a tiny sphere: their area shares round to 0 samples.
  const TriangleMesh mesh =
      shapes::concatenate(shapes::concatenate(shapes::icosphere(2, 1.0),
                                              scaled(shapes::uv_torus(1.0, 0.3, 12, 6), 1e-3, {5, 0, 0})),
                          scaled(shapes::icosphere(1), 1e-3, {-5, 0, 0}));
  const ReferenceMesh R = ReferenceMesh::build(mesh);
  const ComponentBudget b = partition_budget(R, 50);
  ASSERT_EQ(b.num_components(), 3u);
  EXPECT_EQ(sum(b.samples), 50u);
  EXPECT_EQ(b.samples[1], 7u);
  EXPECT_EQ(b.samples[2], 4u);
  EXPECT_EQ(b.samples[0], 50u - 11u);

  // Exactly the minimum works, one less throws.
  EXPECT_EQ(sum(partition_budget(R, 15).samples), 15u);
  EXPECT_THROW(partition_budget(R, 14), InvalidOptions);
  EXPECT_THROW(partition_budget(R, 0), InvalidOptions);
}

TEST(PartitionBudget, TooSmallForTheTopologyThrows) {
  const ReferenceMesh torus = ReferenceMesh::build(shapes::uv_torus(1.0, 0.3, 12, 6));
  EXPECT_THROW(partition_budget(torus, 6), InvalidOptions);
  EXPECT_NO_THROW(partition_budget(torus, 7));
  const ReferenceMesh disk = ReferenceMesh::build(test::grid(4));
  EXPECT_THROW(partition_budget(disk, 2), InvalidOptions);
  EXPECT_EQ(partition_budget(disk, 3).samples[0], 3u);
}

TEST(PartitionBudget, LargestRemainderTiesGoToTheLowerComponent) {
  // Three identical disjoint squares: 3k + 1 samples give the extra sample to component 0.
  TriangleMesh m = test::grid(2);
  m = shapes::concatenate(shapes::concatenate(m, scaled(test::grid(2), 1.0, {2, 0, 0})),
                          scaled(test::grid(2), 1.0, {4, 0, 0}));
  const ComponentBudget b = partition_budget(ReferenceMesh::build(m), 31);
  EXPECT_EQ(b.samples, (std::vector<std::size_t>{11, 10, 10}));
}

TEST(SplitSurfaceFeatures, IdentityAndUniformSpacing) {
  // No features: everything but the corners goes to the surface.
  const SurfaceFeatureSplit none = split_surface_features(100, 2.0, 2.0, 0.0, 0.0, 3);
  EXPECT_EQ(none.surface, 97u);
  EXPECT_EQ(none.feature, 0u);
  EXPECT_EQ(none.corners, 3u);

  // Unit square of area A = 1 with its boundary (L = 4) as feature, 4 corners: hexagonal
  // spacing h gives S = (2/√3)/h² + 4/h + 4.
  for (double h : {0.1, 0.05, 0.01}) {
    const double S = (2.0 / std::sqrt(3.0)) / (h * h) + 4.0 / h + 4.0;
    const auto n = static_cast<std::size_t>(std::llround(S));
    for (bool sqrt_density : {false, true}) {
      const SurfaceFeatureSplit s = split_surface_features(n, 1.0, 1.0, 4.0, 4.0, 4, sqrt_density);
      EXPECT_EQ(s.surface + s.feature + s.corners, n);
      EXPECT_NEAR(double(s.feature), 4.0 / h, 1.0);
    }
  }
  // Weighted: the identity holds for arbitrary masses.
  for (std::size_t n : {5u, 17u, 1000u, 99999u}) {
    const SurfaceFeatureSplit s = split_surface_features(n, 3.7, 1.3, 0.4, 2.9, 5);
    EXPECT_EQ(s.surface + s.feature + s.corners, n);
  }
  EXPECT_THROW(split_surface_features(3, 1.0, 1.0, 1.0, 1.0, 4), InvalidOptions);
}

TEST(PartitionBudget, FeatureSplitWhenRequested) {
  // The boundary of a flat square is a feature (R.feature includes boundary edges).
  const ReferenceMesh R = ReferenceMesh::build(test::grid(8));
  PartitionOptions options;
  options.use_features = true;
  options.corners = {0, 8, 80, 72};
  const ComponentBudget b = partition_budget(R, 500, options);
  EXPECT_EQ(b.samples[0], 500u);
  EXPECT_EQ(b.corner_samples[0], 4u);
  EXPECT_NEAR(b.feature_mass[0], 4.0, 1e-12);
  EXPECT_EQ(b.surface_samples[0] + b.feature_samples[0] + b.corner_samples[0], 500u);
  EXPECT_GT(b.feature_samples[0], 0u);
  options.corners = {1000};
  EXPECT_THROW(partition_budget(R, 500, options), InvalidOptions);
}

}  // namespace
}  // namespace isoremesh
