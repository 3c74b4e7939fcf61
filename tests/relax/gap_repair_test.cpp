// Gap repair (relax/gap_repair.h): on a sphere with six conical pits, uniform relaxation bridges
// the pit bottoms, so that the centroids and edge midpoints of the triangles there lie off the
// input. The tests check what repair_gaps promises: the farthest such point comes closer, every
// vertex stays exactly on R, the changed triangles keep the angle floor, no input vertex is taken
// farther away than `gain` times the largest repaired distance, vertex and face counts stay, and
// any thread count gives the same bits. SurfaceDescent must find the exact nearest point of a
// convex surface from any start.
#include "relax/gap_repair.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "isoremesh/metrics.h"
#include "isoremesh/shapes.h"
#include "mesh/rng.h"
#include "preprocess/preprocess.h"
#include "relax/lloyd.h"
#include "relax/triangle_guards.h"
#include "relax/worker_pool.h"
#include "resample/resample.h"
#include "support/spiky_sphere.h"

namespace isoremesh {
namespace {

using test::all_free;

// A unit icosphere with six cones 0.25 deep and 0.25 rad wide pressed in along ±x, ±y, ±z.
TriangleMesh pitted_sphere() { return test::coned_sphere(-0.25); }

struct Scene {
  TriangleMesh input;
  ReferenceMesh reference;
  EvolvingMesh mesh;
};

// Resampled to 600 vertices (edges about 0.15) and relaxed without pins, snap or gap repair.
Scene relaxed_pitted_sphere() {
  Scene s{pitted_sphere(), {}, {}};
  s.reference = preprocess(s.input, {}, "pitted sphere");
  s.mesh = test::relaxed_mesh(s.reference, 600);
  return s;
}

// The largest distance from the input of the mesh's triangle centroids and edge midpoints.
double farthest_sample(const EvolvingMesh& e, const TriangleBvh& input) {
  double worst = 0.0;
  for (const Triangle& t : e.mesh.triangles()) {
    const Vec3 &a = e.positions[t[0]], &b = e.positions[t[1]], &c = e.positions[t[2]];
    for (const Vec3& p : {(a + b + c) / 3.0, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)})
      worst = std::max(worst, input.closest(p).distance);
  }
  return worst;
}

// Per input vertex: its distance from the mesh.
std::vector<double> distances(const EvolvingMesh& e, const ReferenceMesh& r) {
  const TriangleBvh bvh(e.to_triangle_mesh());
  std::vector<double> d(r.num_vertices());
  for (Index i = 0; i < r.num_vertices(); ++i) d[i] = bvh.closest(r.positions[i]).distance;
  return d;
}

constexpr double kRatio = 0.1;
constexpr double kAngle = 25.0;
constexpr double kGain = 0.9;
constexpr double kNudge = 10.0;

TEST(GapRepair, DescentFindsTheNearestPointOfAConvexSurface) {
  const TriangleMesh sphere = shapes::icosphere(3);
  const ReferenceMesh r = ReferenceMesh::build(sphere);
  const TriangleBvh bvh(sphere);
  relaxation::SurfaceDescent descent(r);
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    const Vec3 p{2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0};
    if (norm(p) < 0.5) continue;
    const auto start = static_cast<Index>(rng.uniform() * r.num_faces()) % r.num_faces();
    const relaxation::SurfaceDescent::Result hit = descent.nearest(p, start);
    EXPECT_NEAR(std::sqrt(hit.distance2), bvh.closest(p).distance, 1e-12) << "query " << k;
    EXPECT_NEAR(norm(hit.position - p), std::sqrt(hit.distance2), 1e-12);
  }
}

TEST(GapRepair, BringsTheFarthestPointsCloserWithinTheGuards) {
  Scene s = relaxed_pitted_sphere();
  const TriangleBvh input(s.input);
  const EvolvingMesh before = s.mesh;
  const double far_before = farthest_sample(before, input);
  const std::vector<double> d_before = distances(before, s.reference);

  std::vector<std::uint8_t> locked(s.mesh.mesh.vertices_size(), 0);
  relaxation::WorkerPool pool(1);
  const relaxation::GapStats stats = relaxation::repair_gaps(s.mesh, s.reference, all_free(s.mesh), locked,
                                                             kRatio, 1000, kAngle, kGain, kNudge, {}, pool);
  EXPECT_GT(stats.candidates, 0u);
  ASSERT_GT(stats.flips + stats.moves, 0u);
  EXPECT_LT(farthest_sample(s.mesh, input), far_before);

  const HalfedgeMesh& m = s.mesh.mesh;
  EXPECT_EQ(m.num_vertices(), before.mesh.num_vertices());
  EXPECT_EQ(m.num_faces(), before.mesh.num_faces());
  // Every vertex exactly on R; every triangle that changed keeps the floor and agrees with the
  // orientation it had.
  for (Index v = 0; v < m.vertices_size(); ++v)
    EXPECT_TRUE(s.mesh.positions[v] == s.reference.point(s.mesh.refs[v]));
  const double floor_sin2 = std::pow(std::sin(kAngle * std::numbers::pi / 180.0), 2);
  std::vector<Triangle> old_triangles = before.mesh.triangles();
  for (Triangle& t : old_triangles) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  std::sort(old_triangles.begin(), old_triangles.end());
  std::size_t changed = 0;
  for (Triangle t : m.triangles()) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
    const bool same = std::binary_search(old_triangles.begin(), old_triangles.end(), t) &&
                      a == before.positions[t[0]] && b == before.positions[t[1]] &&
                      c == before.positions[t[2]];
    if (same) continue;
    ++changed;
    EXPECT_GE(relaxation::min_angle_sin2(a, b, c), floor_sin2);
    EXPECT_GT(dot(cross(b - a, c - a), (a + b + c) / 3.0), 0.0);  // outward on this star-shaped input
  }
  EXPECT_GT(changed, 0u);
  // No input vertex got farther than gain times the farthest repaired distance.
  const std::vector<double> d_after = distances(s.mesh, s.reference);
  for (Index i = 0; i < s.reference.num_vertices(); ++i)
    if (d_after[i] > d_before[i] + 1e-12) {
      EXPECT_LT(d_after[i], kGain * far_before) << "vertex " << i;
    }
}

// Relaxed without pins, snap or gap repair, the spiky sphere's cone tips lie far from the mesh.
// Given as far_input (with their nearest faces), they come closer.
TEST(GapRepair, BringsTheMeshCloserToFarInputVertices) {
  Scene s{test::spiky_sphere(), {}, {}};
  s.reference = preprocess(s.input, {}, "spiky sphere");
  s.mesh = test::relaxed_mesh(s.reference, 600);
  const EvolvingMesh before = s.mesh;
  const HalfedgeMesh& m = s.mesh.mesh;
  TriangleMesh current;
  current.positions = s.mesh.positions;
  std::vector<Index> face_of_triangle;
  for (Index f = 0; f < m.faces_size(); ++f) {
    if (m.is_deleted_face(f)) continue;
    const auto t = m.face_vertices(f);
    current.faces.push_back({t[0], t[1], t[2]});
    face_of_triangle.push_back(f);
  }
  const TriangleBvh bvh(current);
  std::vector<std::array<Index, 2>> far_input;
  double far_before = 0.0;
  for (Index i = 0; i < s.reference.num_vertices(); ++i) {
    const TriangleBvh::Hit hit = bvh.closest(s.reference.positions[i]);
    far_before = std::max(far_before, hit.distance);
    if (hit.distance > 0.03) far_input.push_back({i, face_of_triangle[hit.face]});
  }
  ASSERT_FALSE(far_input.empty());
  std::vector<std::uint8_t> locked(m.vertices_size(), 0);
  relaxation::WorkerPool pool(1);
  const relaxation::GapStats stats = relaxation::repair_gaps(
      s.mesh, s.reference, all_free(s.mesh), locked, 0.2, 1000, kAngle, kGain, kNudge, far_input, pool);
  ASSERT_GT(stats.input_flips + stats.input_moves, 0u);
  const std::vector<double> d_after = distances(s.mesh, s.reference);
  EXPECT_LT(*std::max_element(d_after.begin(), d_after.end()), far_before);
  EXPECT_EQ(m.num_vertices(), before.mesh.num_vertices());
  EXPECT_EQ(m.num_faces(), before.mesh.num_faces());
  for (Index v = 0; v < m.vertices_size(); ++v)
    EXPECT_TRUE(s.mesh.positions[v] == s.reference.point(s.mesh.refs[v]));
}

TEST(GapRepair, LockedAndFixedVerticesStay) {
  Scene s = relaxed_pitted_sphere();
  const EvolvingMesh before = s.mesh;
  std::vector<std::uint8_t> locked(s.mesh.mesh.vertices_size(), 1);
  relaxation::WorkerPool pool(1);
  const relaxation::GapStats stats = relaxation::repair_gaps(s.mesh, s.reference, all_free(s.mesh), locked,
                                                             kRatio, 1000, kAngle, kGain, kNudge, {}, pool);
  EXPECT_EQ(stats.moves, 0u);
  EXPECT_EQ(s.mesh.positions, before.positions);
}

TEST(GapRepair, SameResultForAnyThreadCount) {
  Scene one = relaxed_pitted_sphere();
  Scene two = relaxed_pitted_sphere();
  ASSERT_EQ(one.mesh.positions, two.mesh.positions);
  std::vector<std::uint8_t> locked(one.mesh.mesh.vertices_size(), 0);
  relaxation::WorkerPool pool_one(1), pool_two(2);
  relaxation::repair_gaps(one.mesh, one.reference, all_free(one.mesh), locked, kRatio, 1000, kAngle, kGain,
                          kNudge, {}, pool_one);
  relaxation::repair_gaps(two.mesh, two.reference, all_free(two.mesh), locked, kRatio, 1000, kAngle, kGain,
                          kNudge, {}, pool_two);
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
  EXPECT_EQ(one.mesh.mesh.triangles(), two.mesh.mesh.triangles());
}

// Denser than the input (output edges about 0.05 against 0.08): every face of R is larger than
// the mesh's edges, and the centroids of R's large faces are screened in several fixed chunks.
// A ratio this small makes far samples of many of the mesh's triangles (its chords cut below R's
// faces), so that the comparison covers repairs too.
TEST(GapRepair, SameResultForAnyThreadCountWithLargeInputFaces) {
  Scene one{pitted_sphere(), {}, {}};
  one.reference = preprocess(one.input, {}, "pitted sphere");
  one.mesh = test::relaxed_mesh(one.reference, 5000);
  Scene two = one;
  std::vector<std::uint8_t> locked(one.mesh.mesh.vertices_size(), 0);
  relaxation::WorkerPool pool_one(1), pool_two(2);
  constexpr double kSmallRatio = 0.002;
  const relaxation::GapStats a =
      relaxation::repair_gaps(one.mesh, one.reference, all_free(one.mesh), locked, kSmallRatio, 1000, kAngle,
                              kGain, kNudge, {}, pool_one);
  const relaxation::GapStats b =
      relaxation::repair_gaps(two.mesh, two.reference, all_free(two.mesh), locked, kSmallRatio, 1000, kAngle,
                              kGain, kNudge, {}, pool_two);
  EXPECT_GT(a.flips + a.moves, 0u);
  EXPECT_EQ(a.flips, b.flips);
  EXPECT_EQ(a.moves, b.moves);
  EXPECT_EQ(a.input_flips, b.input_flips);
  EXPECT_EQ(a.input_moves, b.input_moves);
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
  EXPECT_EQ(one.mesh.mesh.triangles(), two.mesh.mesh.triangles());
}

TEST(GapRepair, RelaxWithGapRepairBringsThePitsCloser) {
  Scene s{pitted_sphere(), {}, {}};
  s.reference = preprocess(s.input, {}, "pitted sphere");
  const TriangleBvh input(s.input);
  ResampleOptions resample_options;
  resample_options.target_vertices = 600;
  const EvolvingMesh start = resample(s.reference, resample_options);
  RelaxOptions options;
  options.threads = 1;
  EvolvingMesh off = start;
  relax(off, s.reference, options);
  options.gap_far_ratio = kRatio;
  options.gap_min_angle_deg = kAngle;
  EvolvingMesh on = start;
  const RelaxStats stats = relax(on, s.reference, options);
  EXPECT_GT(stats.gap_flips + stats.gap_moves, 0u);
  EXPECT_LT(farthest_sample(on, input), farthest_sample(off, input));
  EXPECT_EQ(on.mesh.num_vertices(), off.mesh.num_vertices());
  EXPECT_EQ(on.mesh.num_faces(), off.mesh.num_faces());
}

TEST(GapRepair, OptionsAreValidated) {
  Scene s = relaxed_pitted_sphere();
  RelaxOptions options;
  options.iterations = 1;
  options.gap_far_ratio = -1.0;
  EXPECT_ANY_THROW(relax(s.mesh, s.reference, options));
  options.gap_far_ratio = NAN;
  EXPECT_ANY_THROW(relax(s.mesh, s.reference, options));
  options.gap_far_ratio = 0.25;
  options.gap_min_angle_deg = 60.0;
  EXPECT_ANY_THROW(relax(s.mesh, s.reference, options));
  options.gap_min_angle_deg = 35.0;
  options.gap_gain = 0.0;
  EXPECT_ANY_THROW(relax(s.mesh, s.reference, options));
}

}  // namespace
}  // namespace isoremesh
