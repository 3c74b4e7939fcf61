// Tests for the mutual tessellation soup (ALGORITHM.md §8.1, §8.2 edge samples, "Tests for §8").
#include "resample/mutual_tessellation.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "resample/resample_test_support.h"
#include "resample/triangle_sampling.h"

namespace isoremesh {
namespace {

Vec3 position(const ReferenceMesh& R, const MutualTessellation& mt, Index v) {
  return v < mt.num_old_vertices ? R.positions[v] : R.point(mt.new_points[v - mt.num_old_vertices]);
}

// Invariants of the soup against its reference mesh.
void check_soup(const ReferenceMesh& R, const MutualTessellation& mt, std::size_t expected_new) {
  ASSERT_EQ(mt.num_old_vertices, R.num_vertices());
  ASSERT_EQ(mt.new_points.size(), expected_new);
  ASSERT_EQ(mt.triangle_face.size(), mt.triangles.size());
  const test::SoupTopology ref = test::reference_topology(R);
  const test::SoupTopology soup = test::soup_topology(mt.num_vertices(), mt.triangles);
  EXPECT_EQ(soup.euler(), ref.euler()) << "V - E + F changed";
  EXPECT_EQ(soup.repeated_directed_edges, 0u) << "an edge has > 2 faces or inconsistent orientation";
  EXPECT_EQ(soup.degenerate_faces, 0u);
  EXPECT_EQ(soup.used_vertices, ref.used_vertices + expected_new) << "every new point is used";
  // The boundary stays the boundary (split only by edge samples on it).
  std::size_t boundary_edge_points = 0;
  for (std::size_t k = 0; k < mt.num_edge_points; ++k) {
    const SurfacePoint& p = mt.new_points[k];
    const int zero = p.bary[0] == 0.0 ? 0 : (p.bary[1] == 0.0 ? 1 : 2);
    if (R.is_boundary_edge(face_edge(p.face, (zero + 1) % 3))) ++boundary_edge_points;
  }
  EXPECT_EQ(soup.boundary_edges, ref.boundary_edges + boundary_edge_points);

  for (const SurfacePoint& p : mt.new_points) {
    ASSERT_LT(p.face, R.num_faces());
    for (double b : p.bary) {
      ASSERT_GE(b, 0.0);
      ASSERT_LE(b, 1.0);
    }
    ASSERT_NEAR(p.bary[0] + p.bary[1] + p.bary[2], 1.0, 1e-15);
  }
  // No zero-area triangle, orientation agrees with the reference face it lies in.
  for (std::size_t t = 0; t < mt.triangles.size(); ++t) {
    const Triangle& tri = mt.triangles[t];
    const Vec3 a = position(R, mt, tri[0]), b = position(R, mt, tri[1]), c = position(R, mt, tri[2]);
    const Vec3 n = cross(b - a, c - a);
    ASSERT_GT(norm(n), 0.0) << "zero-area triangle " << t;
    ASSERT_GT(dot(n, R.face_normals[mt.triangle_face[t]]), 0.0) << "flipped triangle " << t;
  }
  // Every new surface sample lies in the face whose triangles use it.
  for (std::size_t t = 0; t < mt.triangles.size(); ++t)
    for (Index v : mt.triangles[t]) {
      if (v >= mt.num_old_vertices + mt.num_edge_points) {
        ASSERT_EQ(mt.new_points[v - mt.num_old_vertices].face, mt.triangle_face[t]);
      }
    }
}

TEST(MutualTessellation, OctahedronAndGrid) {
  const ReferenceMesh oct = ReferenceMesh::build(test::octahedron());
  for (std::size_t S : {4u, 5u, 30u, 1000u}) {
    SCOPED_TRACE(S);
    check_soup(oct, build_mutual_tessellation(oct, S, 1), S);
  }
  const ReferenceMesh grid = ReferenceMesh::build(test::grid(6, true));
  for (std::size_t S : {3u, 50u, 2000u}) {
    SCOPED_TRACE(S);
    const MutualTessellation mt = build_mutual_tessellation(grid, S, 2);
    check_soup(grid, mt, S);
    EXPECT_EQ(mt.triangles.size(), grid.num_faces() + 2 * S);
  }
}

TEST(MutualTessellation, ProceduralShapesKeepTheirTopology) {
  const std::vector<std::pair<const char*, TriangleMesh>> shapes_to_test = {
      {"icosphere", shapes::icosphere(2)},
      {"torus", shapes::uv_torus(1.0, 0.35, 20, 10)},
      {"open cylinder", shapes::open_cylinder(1.0, 2.0, 12, 3)},
      {"disk with holes", shapes::disk_with_holes(2, 8)},
      {"two components", shapes::two_components()},
      {"skinny plane", shapes::skinny_plane(32)},
  };
  for (const auto& [name, mesh] : shapes_to_test) {
    SCOPED_TRACE(name);
    const ReferenceMesh R = ReferenceMesh::build(mesh);
    for (std::size_t S : {30u, 777u}) check_soup(R, build_mutual_tessellation(R, S, 42), S);
  }
}

TEST(MutualTessellation, DeterministicForASeed) {
  const ReferenceMesh R = ReferenceMesh::build(shapes::icosphere(2));
  const MutualTessellation a = build_mutual_tessellation(R, 600, 9);
  const MutualTessellation b = build_mutual_tessellation(R, 600, 9);
  const MutualTessellation c = build_mutual_tessellation(R, 600, 10);
  EXPECT_EQ(a.triangles, b.triangles);
  ASSERT_EQ(a.new_points.size(), b.new_points.size());
  bool all_equal = true, any_differs = false;
  for (std::size_t i = 0; i < a.new_points.size(); ++i) {
    all_equal = all_equal && a.new_points[i].face == b.new_points[i].face &&
                a.new_points[i].bary == b.new_points[i].bary;
    any_differs = any_differs || a.new_points[i].bary != c.new_points[i].bary;
  }
  EXPECT_TRUE(all_equal);
  EXPECT_TRUE(any_differs) << "another seed should give other samples";
}

TEST(MutualTessellation, CountsMatchTheSampleCounts) {
  const ReferenceMesh R = ReferenceMesh::build(shapes::two_components());
  const ComponentBudget budget = partition_budget(R, 5000);
  const std::vector<std::uint32_t> counts = triangle_sample_counts(R, budget);
  MutualTessellationOptions options;
  const MutualTessellation mt = build_mutual_tessellation(R, budget, EdgeSamples{}, options);
  std::vector<std::uint32_t> per_face(R.num_faces(), 0);
  for (const SurfacePoint& p : mt.new_points) ++per_face[p.face];
  EXPECT_EQ(per_face, counts);
  // Per component exactly its budget.
  std::vector<std::size_t> per_component(budget.num_components(), 0);
  for (const SurfacePoint& p : mt.new_points) ++per_component[budget.component_of_face[p.face]];
  EXPECT_EQ(per_component, budget.surface_samples);
}

TEST(MutualTessellation, DensityConcentratesSamples) {
  // Density 1 on the left of the unit square rising to 10 on the right: more samples on the
  // right, both between faces (counts) and inside faces (linear-density sampling).
  ReferenceMesh R = ReferenceMesh::build(test::grid(4));
  for (Index v = 0; v < R.num_vertices(); ++v) R.density[v] = 1.0 + 9.0 * R.positions[v].x;
  const MutualTessellation mt = build_mutual_tessellation(R, 4000, 5);
  check_soup(R, mt, 4000);
  // Expected fraction right of x = 0.5: ∫_{0.5}^{1} (1 + 9x) dx / ∫_0^1 (1 + 9x) dx = 3.875 / 5.5.
  std::size_t right = 0;
  for (const SurfacePoint& p : mt.new_points) right += R.point(p).x > 0.5 ? 1 : 0;
  EXPECT_NEAR(double(right) / 4000.0, 3.875 / 5.5, 0.02);
  // Inside faces too: on the square split into two triangles, counts alone (uniform inside each
  // face) would give a mean x of (7·2/3 + 4·1/3)/11 ≈ 0.545; the linear density gives
  // ∫x(1 + 9x) / ∫(1 + 9x) = 3.5/5.5 ≈ 0.636.
  ReferenceMesh square = ReferenceMesh::build(test::grid(1));
  for (Index v = 0; v < square.num_vertices(); ++v) square.density[v] = 1.0 + 9.0 * square.positions[v].x;
  const MutualTessellation two = build_mutual_tessellation(square, 4000, 6);
  check_soup(square, two, 4000);
  double sum_x = 0.0;
  for (const SurfacePoint& p : two.new_points) sum_x += square.point(p).x;
  EXPECT_NEAR(sum_x / 4000.0, 3.5 / 5.5, 0.02);
}

// Edge samples on every third edge of a grid, interior and boundary: shared ids across faces.
TEST(MutualTessellation, EdgeSamplesAreSharedBetweenFaces) {
  const ReferenceMesh R = ReferenceMesh::build(test::grid(5, true));
  EdgeSamples edges;
  edges.offsets.assign(3 * R.num_faces() + 1, 0);
  std::size_t interior_points = 0, boundary_points = 0;
  for (Index fe = 0; fe < 3 * R.num_faces(); ++fe) {
    const bool canonical = R.is_boundary_edge(fe) || fe < R.across[fe];
    std::size_t m = 0;
    if (canonical && fe % 3 == 0) {
      m = 1 + fe % 4;  // 1..4 points
      for (std::size_t q = 1; q <= m; ++q)
        edges.t.push_back(double(q) / double(m + 1) - 0.01 * double(q % 2));
      (R.is_boundary_edge(fe) ? boundary_points : interior_points) += m;
    }
    edges.offsets[fe + 1] = edges.offsets[fe] + m;
  }
  ASSERT_GT(interior_points, 0u);
  ASSERT_GT(boundary_points, 0u);
  const ComponentBudget budget = partition_budget(R, 120);
  MutualTessellationOptions options;
  options.seed = 3;
  const MutualTessellation mt = build_mutual_tessellation(R, budget, edges, options);
  EXPECT_EQ(mt.num_edge_points, interior_points + boundary_points);
  check_soup(R, mt, 120 + mt.num_edge_points);
  // One extra triangle per edge point per incident face.
  EXPECT_EQ(mt.triangles.size(), R.num_faces() + 2 * 120 + 2 * interior_points + boundary_points);
  // Edge samples sit on their reference edge: weights 1 - t and t at its ends.
  for (Index fe = 0, k = 0; fe < 3 * R.num_faces(); ++fe)
    for (std::size_t q = edges.offsets[fe]; q < edges.offsets[fe + 1]; ++q, ++k) {
      const SurfacePoint& p = mt.new_points[k];
      EXPECT_EQ(p.face, face_of(fe));
      EXPECT_EQ(p.bary[static_cast<std::size_t>(edge_of(fe))], 1.0 - edges.t[q]);
      EXPECT_EQ(p.bary[static_cast<std::size_t>((edge_of(fe) + 1) % 3)], edges.t[q]);
    }

  // Samples on the non-canonical side are refused.
  EdgeSamples wrong;
  wrong.offsets.assign(3 * R.num_faces() + 1, 0);
  Index non_canonical = kInvalidIndex;
  for (Index fe = 0; fe < 3 * R.num_faces() && non_canonical == kInvalidIndex; ++fe)
    if (!R.is_boundary_edge(fe) && fe > R.across[fe]) non_canonical = fe;
  ASSERT_NE(non_canonical, kInvalidIndex);
  wrong.t = {0.5};
  for (Index fe = non_canonical; fe < 3 * R.num_faces(); ++fe) wrong.offsets[fe + 1] = 1;
  EXPECT_THROW(build_mutual_tessellation(R, budget, wrong, options), InvalidInput);
  EdgeSamples short_offsets;
  short_offsets.offsets = {0, 1};
  short_offsets.t = {0.5};
  EXPECT_THROW(build_mutual_tessellation(R, budget, short_offsets, options), InvalidInput);
}

TEST(MutualTessellation, TooSmallBudgetThrows) {
  const ReferenceMesh R = ReferenceMesh::build(shapes::uv_torus(1.0, 0.3, 12, 6));
  EXPECT_THROW(build_mutual_tessellation(R, 6, 1), InvalidOptions);
}

// Timing on the paper's horse (97k faces): the brief asks for well under 0.1 s at S = 6000.
TEST(MutualTessellationPerformance, Horse) {
  const auto mesh = test::read_binary_ply(std::string(ISOREMESH_SHARED_DIR) + "/meshes/horse.ply");
  if (!mesh) GTEST_SKIP() << "horse.ply not available";
  const ReferenceMesh R = ReferenceMesh::build(*mesh);
  const auto start = std::chrono::steady_clock::now();
  const MutualTessellation mt = build_mutual_tessellation(R, 6000, 1);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("seconds", std::to_string(seconds));
  std::printf("horse: %u faces, S = 6000: %.4f s, %zu triangles\n", R.num_faces(), seconds,
              mt.triangles.size());
  check_soup(R, mt, 6000);
  // Time is recorded, not asserted: speed targets are checked by bench/.
}

// The 2.5M-face stand-in for a large scan; disabled by default (reading 47 MB): run with
// --gtest_also_run_disabled_tests.
TEST(MutualTessellationPerformance, DISABLED_Nefertiti2500kFaces) {
  const auto mesh =
      test::read_binary_ply(std::string(ISOREMESH_SHARED_DIR) + "/meshes/nefertiti_x25_1.25M.ply");
  if (!mesh) GTEST_SKIP() << "nefertiti_x25_1.25M.ply not available";
  const ReferenceMesh R = ReferenceMesh::build(*mesh);
  const auto start = std::chrono::steady_clock::now();
  const MutualTessellation mt = build_mutual_tessellation(R, 416'000, 1);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("seconds", std::to_string(seconds));
  std::printf("nefertiti x25: %u faces, S = 416000: %.3f s, %zu triangles\n", R.num_faces(), seconds,
              mt.triangles.size());
  const test::SoupTopology soup = test::soup_topology(mt.num_vertices(), mt.triangles);
  EXPECT_EQ(soup.euler(), test::reference_topology(R).euler());
  EXPECT_EQ(soup.repeated_directed_edges, 0u);
  EXPECT_EQ(mt.new_points.size(), 416'000u);
  // Time is recorded, not asserted: speed targets are checked by bench/.
}

}  // namespace
}  // namespace isoremesh
