// End-to-end runs of the whole pipeline on procedural meshes with known topology, checking the
// guarantees (exact count, same topology, valid and oriented output, every vertex on the input)
// and quality thresholds.
#include "isoremesh/remesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/features.h"
#include "isoremesh/metrics.h"
#include "isoremesh/shapes.h"

namespace isoremesh {
namespace {

struct Expect {
  double min_avg_angle = 50.0;
  double min_angle = 25.0;
};

RemeshResult check_run(const TriangleMesh& input, std::size_t n, const Expect& expect,
                       RemeshOptions options = {}) {
  options.target_vertices = n;
  RemeshResult result = remesh(input, options);
  EXPECT_EQ(result.mesh.num_vertices(), n);
  const Topology in = compute_topology(input);
  const Topology out = compute_topology(result.mesh);
  EXPECT_TRUE(same_topology(in, out))
      << "genus " << in.genus << " -> " << out.genus << ", components " << in.components << " -> "
      << out.components << ", boundary loops " << in.boundary_loops << " -> " << out.boundary_loops;
  EXPECT_TRUE(out.oriented);
  EXPECT_TRUE(out.edge_manifold);
  EXPECT_TRUE(out.vertex_manifold);
  EXPECT_EQ(out.degenerate_faces, 0u);
  EXPECT_EQ(out.duplicate_faces, 0u);
  // Every output vertex is its surface point evaluated on the input, bit for bit.
  EXPECT_EQ(result.surface_points.size(), n);
  for (std::size_t v = 0; v < n; ++v)
    EXPECT_EQ(result.mesh.positions[v], evaluate(input, result.surface_points[v]));
  const AngleStats angles = compute_angle_stats(result.mesh);
  EXPECT_GE(angles.avg_min_angle_deg, expect.min_avg_angle);
  EXPECT_GE(angles.min_angle_deg, expect.min_angle);
  return result;
}

// The result must not depend on the thread count.
void expect_same_for_one_and_two_threads(const TriangleMesh& input, RemeshOptions options) {
  options.threads = 1;
  const RemeshResult one = remesh(input, options);
  options.threads = 2;
  const RemeshResult two = remesh(input, options);
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
  EXPECT_EQ(one.mesh.faces, two.mesh.faces);
}

TEST(Remesh, Icosphere) { check_run(shapes::icosphere(4), 1500, {52.0, 30.0}); }
TEST(Remesh, IcosphereUpsampled) { check_run(shapes::icosphere(2), 1200, {52.0, 30.0}); }
TEST(Remesh, Torus) { check_run(shapes::uv_torus(1.0, 0.35, 80, 40), 1500, {52.0, 30.0}); }
TEST(Remesh, Genus3) { check_run(shapes::genus_surface(3, 40), 2000, {51.0, 25.0}); }
TEST(Remesh, TwoComponents) { check_run(shapes::two_components(), 1500, {51.0, 25.0}); }
TEST(Remesh, OpenCylinder) { check_run(shapes::open_cylinder(1.0, 2.0, 48, 16), 800, {50.0, 25.0}); }
TEST(Remesh, SkinnyPlaneKeepsItsSquareCorners) {
  RemeshOptions options;
  options.corner_angle_deg = 45.0;  // the square's corners are turns of the boundary
  const TriangleMesh input = shapes::skinny_plane(64);
  const RemeshResult r = check_run(input, 800, {50.0, 25.0}, options);
  for (const Vec3& corner : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}}) {
    bool found = false;
    for (const Vec3& p : r.mesh.positions) found = found || p == corner;
    EXPECT_TRUE(found) << corner.x << " " << corner.y;
  }
}
TEST(Remesh, CubeWithFeatures) {
  RemeshOptions options;
  options.feature_angle_deg = 40.0;
  const RemeshResult r = check_run(shapes::cube(10), 1500, {50.0, 25.0}, options);
  // Every cube corner is an output vertex, exactly.
  std::size_t corners = 0;
  for (const Vec3& p : r.mesh.positions)
    if (std::abs(p.x) == 1.0 && std::abs(p.y) == 1.0 && std::abs(p.z) == 1.0) ++corners;
  EXPECT_EQ(corners, 8u);
}

TEST(Remesh, ReportsTheRelaxationPhases) {
  RemeshOptions options;
  options.feature_angle_deg = 40.0;
  const RemeshResult r = check_run(shapes::cube(10), 600, {50.0, 25.0}, options);
  double relax_stage = -1.0;
  for (const auto& t : r.timings)
    if (t.stage == "relax") relax_stage = t.seconds;
  ASSERT_GE(relax_stage, 0.0);
  std::vector<std::string> names;
  double sum = 0.0;
  for (const auto& p : r.relax.phases) {
    names.push_back(p.stage);
    EXPECT_GE(p.seconds, 0.0) << p.stage;
    sum += p.seconds;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"setup", "lloyd", "features", "flips", "pins", "snap", "polish",
                                             "gaps"}));
  // The phases are disjoint parts of the stage; the cube's vertices move and its creases flip.
  EXPECT_LE(sum, relax_stage);
  EXPECT_GT(r.relax.phases[1].seconds, 0.0);
  EXPECT_GT(r.relax.phases[2].seconds, 0.0);
  EXPECT_GT(r.relax.phases[3].seconds, 0.0);
}

// A plate with a round hole and a square outline (boundaries are features): the feature
// tolerance samples the hole's rim more densely, with the plate around it graded to match, and
// makes the outline's 90° turns corners, kept exactly.
TEST(Remesh, FeatureToleranceFollowsACurvedLineAndKeepsKinks) {
  const TriangleMesh input = shapes::plane_with_hole(1.0, 0.25, 32);
  const FeatureSkeletonInfo lines = extract_feature_skeleton(input, {});
  auto feature_distance = [&](const RemeshResult& r) {
    return feature_edge_distance(input, lines.edges, r.mesh, r.feature_edges);
  };
  RemeshOptions options;
  const RemeshResult plain = check_run(input, 300, {50.0, 25.0}, options);
  options.feature_tolerance = 5e-4;
  const RemeshResult graded = check_run(input, 300, {50.0, 25.0}, options);
  EXPECT_LT(feature_distance(graded), 0.5 * feature_distance(plain));
  for (const Vec3& corner :
       {Vec3{-0.5, -0.5, 0}, Vec3{0.5, -0.5, 0}, Vec3{0.5, 0.5, 0}, Vec3{-0.5, 0.5, 0}}) {
    bool found = false;
    for (const Vec3& p : graded.mesh.positions) found = found || p == corner;
    EXPECT_TRUE(found) << corner.x << " " << corner.y;
  }
  // More vertices on the rim than without the tolerance.
  auto on_rim = [](const RemeshResult& r) {
    std::size_t n = 0;  // feature edges of the hole (the outline is farther out)
    for (const auto& [a, b] : r.feature_edges) {
      const Vec3& p = r.mesh.positions[a];
      n += std::hypot(p.x, p.y) < 0.3 ? 1 : 0;
    }
    return n;
  };
  EXPECT_GT(on_rim(graded), on_rim(plain));
  options.target_vertices = 300;
  expect_same_for_one_and_two_threads(input, options);
}

// The automatic tolerance (the default with crease detection on): at 120 vertices uniform spacing
// cuts the plate's hole by more than kAutoFeatureTrigger, so the hole's rim is refined; at 600 it
// does not, and the result is the same as with the tolerance off (and the same corners). Without crease
// detection the default is off.
TEST(Remesh, TheDefaultToleranceRefinesOnlyBadlyCutLines) {
  const TriangleMesh input = shapes::plane_with_hole(1.0, 0.25, 32);
  const FeatureSkeletonInfo lines = extract_feature_skeleton(input, {});
  auto feature_distance = [&](const RemeshResult& r) {
    return feature_edge_distance(input, lines.edges, r.mesh, r.feature_edges);
  };
  const double diagonal = std::sqrt(2.0);
  RemeshOptions options;
  options.feature_angle_deg = 40.0;
  ASSERT_EQ(options.feature_tolerance, kFeatureToleranceAuto);
  RemeshOptions off = options;
  off.feature_tolerance = 0.0;
  const RemeshResult coarse_auto = check_run(input, 120, {45.0, 20.0}, options);
  const RemeshResult coarse_off = check_run(input, 120, {45.0, 20.0}, off);
  EXPECT_GT(feature_distance(coarse_off), kAutoFeatureTrigger * diagonal);
  EXPECT_LT(feature_distance(coarse_auto), 0.5 * feature_distance(coarse_off));
  const RemeshResult fine_auto = check_run(input, 600, {50.0, 25.0}, options);
  // (the outline's 90° turns become corners with any tolerance; here too, to compare the rest)
  off.corner_angle_deg = kToleranceKinkAngleDeg;
  const RemeshResult fine_off = check_run(input, 600, {50.0, 25.0}, off);
  EXPECT_EQ(fine_auto.mesh.positions, fine_off.mesh.positions);
  EXPECT_EQ(fine_auto.mesh.faces, fine_off.mesh.faces);
  // Without --features: off, whatever the line.
  RemeshOptions plain;
  RemeshOptions plain_off = plain;
  plain_off.feature_tolerance = 0.0;
  EXPECT_EQ(check_run(input, 120, {45.0, 20.0}, plain).mesh.positions,
            check_run(input, 120, {45.0, 20.0}, plain_off).mesh.positions);
  options.target_vertices = 120;
  expect_same_for_one_and_two_threads(input, options);
}

// The surface tolerance (default with --features): a capped cylinder whose side the budget spacing
// cuts by more than the default tolerance gets a denser side, which then follows the input more
// closely; without --features it is off (the same output as with it off explicitly).
TEST(Remesh, TheDefaultSurfaceToleranceRefinesTheCurvedSide) {
  const TriangleMesh input = shapes::capped_cylinder(1.0, 1.0, 128, 16);
  const std::size_t kN = 400;
  RemeshOptions options;
  options.feature_angle_deg = 40.0;
  ASSERT_EQ(options.surface_tolerance, kSurfaceToleranceAuto);
  RemeshOptions off = options;
  off.surface_tolerance = 0.0;
  const RemeshResult with = check_run(input, kN, {48.0, 25.0}, options);
  const RemeshResult without = check_run(input, kN, {48.0, 25.0}, off);
  // On the side, away from the rims (whose chords are the feature lines' business): output
  // vertices, and how far the input's vertices at mid-height are from the output.
  auto side_vertices = [](const RemeshResult& r) {
    std::size_t n = 0;
    for (const Vec3& p : r.mesh.positions) n += std::hypot(p.x, p.y) > 0.99 && std::abs(p.z) < 0.4 ? 1 : 0;
    return n;
  };
  auto side_error = [&](const RemeshResult& r) {
    const TriangleBvh bvh(r.mesh);
    double e = 0.0;
    for (const Vec3& p : input.positions)
      if (std::abs(p.z) < 1e-9 && std::hypot(p.x, p.y) > 0.99) e = std::max(e, bvh.closest(p).distance);
    return e;
  };
  EXPECT_GT(side_vertices(with), side_vertices(without) + side_vertices(without) / 10);
  EXPECT_LT(side_error(with), 0.9 * side_error(without));
  RemeshOptions plain;
  RemeshOptions plain_off = plain;
  plain_off.surface_tolerance = 0.0;
  EXPECT_EQ(check_run(input, kN, {48.0, 25.0}, plain).mesh.positions,
            check_run(input, kN, {48.0, 25.0}, plain_off).mesh.positions);
  options.target_vertices = kN;
  expect_same_for_one_and_two_threads(input, options);
}

TEST(Remesh, SlicedCadCylinderWithFeatures) {
  // A CAD-style tessellation: one ring of needles (height 3, width 0.13) and fans of slivers on
  // the caps. Slicing must keep the exact count, the topology, the crease circles and the surface
  // points on the input faces (checked bit for bit in check_run).
  const TriangleMesh input = shapes::capped_cylinder(1.0, 3.0, 48, 1, 1);
  for (const RelocationMethod relocation : {RelocationMethod::trace, RelocationMethod::patch}) {
    SCOPED_TRACE(relocation == RelocationMethod::trace ? "trace" : "patch");
    RemeshOptions options;
    options.feature_angle_deg = 40.0;
    options.slice = true;
    options.relocation = relocation;
    options.threads = 1;
    const RemeshResult r = check_run(input, 1200, {48.0, 20.0}, options);
    EXPECT_TRUE(r.slice.enabled);
    EXPECT_EQ(r.slice.faces_before, input.num_faces());
    EXPECT_GT(r.slice.faces_after, 4 * input.num_faces());
    EXPECT_GT(r.slice.edges_cut, 0u);
    bool timed = false;
    for (const auto& t : r.timings) timed = timed || t.stage == "slice";
    EXPECT_TRUE(timed);
    // Every feature vertex lies on a crease circle (|z| = 1.5) of the input.
    std::size_t on_circles = 0;
    for (const auto& e : r.feature_edges)
      for (const Index v : e) {
        EXPECT_NEAR(std::abs(r.mesh.positions[v].z), 1.5, 1e-12);
        ++on_circles;
      }
    EXPECT_GT(on_circles, 100u);
  }
}

TEST(Remesh, SlicingIsDeterministicAcrossThreadCounts) {
  const TriangleMesh input = shapes::capped_cylinder(1.0, 3.0, 48, 1, 1);
  RemeshOptions options;
  options.target_vertices = 600;
  options.iterations = 20;
  options.feature_angle_deg = 40.0;
  options.slice = true;
  expect_same_for_one_and_two_threads(input, options);
}

TEST(Remesh, DeterministicAcrossThreadCounts) {
  const TriangleMesh input = shapes::uv_torus(1.0, 0.35, 60, 30);
  RemeshOptions options;
  options.target_vertices = 800;
  options.iterations = 20;
  options.seed = 5;
  expect_same_for_one_and_two_threads(input, options);
}

TEST(Remesh, PatchRelocationIsDeterministicAcrossThreadCounts) {
  // The paper's relocation with its shared cache, with features (patches meet barriers) and a
  // cache small enough to evict.
  const TriangleMesh input = shapes::capped_cylinder(1.0, 3.0, 48, 8, 8);
  RemeshOptions options;
  options.target_vertices = 900;
  options.iterations = 15;
  options.feature_angle_deg = 40.0;
  options.relocation = RelocationMethod::patch;
  options.patch_cache_mb = 1;
  expect_same_for_one_and_two_threads(input, options);
  options.feature_angle_deg = -1.0;
  options.target_vertices = 700;
  expect_same_for_one_and_two_threads(shapes::uv_torus(1.0, 0.35, 60, 30), options);
}

TEST(Remesh, RejectsBadOptions) {
  RemeshOptions options;
  EXPECT_THROW(remesh(shapes::icosphere(1), options), InvalidOptions);  // no target
  options.target_vertices = 3;
  EXPECT_THROW(remesh(shapes::icosphere(1), options), InvalidOptions);  // below a sphere's minimum
  options.target_vertices = 100;
  options.slice = true;
  options.slice_spacing = 0.0;
  EXPECT_THROW(remesh(shapes::icosphere(1), options), InvalidOptions);  // no grid spacing
  options.slice = false;
  options.surface_tolerance = -0.5;
  EXPECT_THROW(remesh(shapes::icosphere(1), options), InvalidOptions);  // a negative surface tolerance
}

}  // namespace
}  // namespace isoremesh
