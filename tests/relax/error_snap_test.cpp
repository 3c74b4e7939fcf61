// Error snap (relax/error_pins.h, snap_far_points): on a sphere with six cones, uniform
// relaxation rounds the tips off. A snap pass moves nearby vertices
// exactly onto far input vertices; the tests check what it promises: the snapped vertices sit on
// input vertices, their fans keep the angle floor and do not turn over, no input vertex ends up
// farther than `gain` times the snapped distance because of a snap, the farthest input vertex
// comes closer, a refusing `settle` leaves the mesh as it was, and any thread count gives the
// same bits (also for the probe of a move's error, which splits large regions on a pool).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "isoremesh/metrics.h"
#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"
#include "relax/error_pins.h"
#include "relax/lloyd.h"
#include "relax/triangle_guards.h"
#include "relax/worker_pool.h"
#include "resample/resample.h"
#include "support/double_cone.h"
#include "support/spiky_sphere.h"

namespace isoremesh {
namespace {

using test::all_free;
using test::spiky_sphere;

struct Scene {
  ReferenceMesh reference;
  EvolvingMesh mesh;
};

// Resampled to 600 vertices and relaxed without pins or snaps: the spikes are cut.
Scene relaxed_spiky_sphere() {
  Scene s{preprocess(spiky_sphere(), {}, "spiky sphere"), {}};
  s.mesh = test::relaxed_mesh(s.reference, 600);
  return s;
}

// Per reference vertex: its distance from the mesh.
std::vector<double> distances(const EvolvingMesh& e, const ReferenceMesh& r) {
  const TriangleBvh bvh(e.to_triangle_mesh());
  std::vector<double> d(r.num_vertices());
  for (Index i = 0; i < r.num_vertices(); ++i) d[i] = bvh.closest(r.positions[i]).distance;
  return d;
}

double mean_edge(const EvolvingMesh& e) {
  double sum = 0.0;
  int n = 0;
  for (const Triangle& t : e.mesh.triangles())
    for (int k = 0; k < 3; ++k) {
      sum += norm(e.positions[t[static_cast<std::size_t>((k + 1) % 3)]] -
                  e.positions[t[static_cast<std::size_t>(k)]]);
      ++n;
    }
  return sum / n;
}

constexpr double kRatio = 0.25;
constexpr double kAngle = 20.0;
constexpr double kGain = 0.9;

TEST(ErrorSnap, MovesVerticesOntoFarInputVerticesWithinTheGuards) {
  Scene s = relaxed_spiky_sphere();
  const EvolvingMesh before = s.mesh;
  const std::vector<double> far_before = distances(before, s.reference);
  const double h = mean_edge(before);
  // The test shape shows the problem: the spike tips are far from the relaxed mesh.
  ASSERT_GT(*std::max_element(far_before.begin(), far_before.end()), 0.5 * h);

  std::vector<std::uint8_t> snapped(s.mesh.mesh.vertices_size(), 0);
  relaxation::WorkerPool pool(1);
  const relaxation::SnapStats stats = relaxation::snap_far_points(
      s.mesh, s.reference, all_free(s.mesh), snapped, kRatio, 1000, kAngle, kGain, {}, pool);
  EXPECT_GT(stats.candidates, 0u);
  ASSERT_GT(stats.snapped, 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(snapped.begin(), snapped.end(), 1)), stats.snapped);
  EXPECT_EQ(stats.undone, 0u);

  const double floor_sin2 = std::pow(std::sin(kAngle * std::numbers::pi / 180.0), 2);
  const HalfedgeMesh& m = s.mesh.mesh;
  for (Index v = 0; v < m.vertices_size(); ++v) {
    if (!snapped[v]) {
      EXPECT_TRUE(s.mesh.positions[v] == before.positions[v]) << "vertex " << v << " moved";
      continue;
    }
    // Exactly on a vertex of R, through its surface point.
    const SurfacePoint& p = s.mesh.refs[v];
    const int ones = static_cast<int>(std::count(p.bary.begin(), p.bary.end(), 1.0));
    EXPECT_EQ(ones, 1) << "vertex " << v;
    EXPECT_TRUE(s.mesh.positions[v] == s.reference.point(p));
    // No snapped vertex is next to another one.
    m.for_each_outgoing(v, [&](Index hh) { EXPECT_FALSE(snapped[m.to_vertex(hh)]) << "vertex " << v; });
    // The fan keeps the angle floor and no triangle of it turns over.
    m.for_each_outgoing(v, [&](Index hh) {
      const Index a = m.to_vertex(hh), b = m.to_vertex(m.next(hh));
      const Vec3 &pa = s.mesh.positions[a], &pb = s.mesh.positions[b];
      EXPECT_GE(relaxation::min_angle_sin2(s.mesh.positions[v], pa, pb), floor_sin2) << "vertex " << v;
      EXPECT_GT(dot(cross(pa - s.mesh.positions[v], pb - s.mesh.positions[v]),
                    cross(pa - before.positions[v], pb - before.positions[v])),
                0.0);
    });
  }
  // The farthest input vertex came closer; no input vertex got farther than the largest distance
  // a snap removed allows (gain times the farthest candidate's distance).
  const std::vector<double> far_after = distances(s.mesh, s.reference);
  const double worst_before = *std::max_element(far_before.begin(), far_before.end());
  const double worst_after = *std::max_element(far_after.begin(), far_after.end());
  EXPECT_LT(worst_after, worst_before);
  for (Index i = 0; i < s.reference.num_vertices(); ++i)
    if (far_after[i] > far_before[i] + 1e-12) {
      EXPECT_LT(far_after[i], kGain * worst_before) << "vertex " << i;
    }
}

// Two flat cones on one rim of 4096 vertices, each fanned from its apex: the rim is a crease that
// the coarse mesh cuts, so thousands of rim vertices are nearly equally far, and every measured
// move gathers the rim's vertices within a spoke. A pass measures at most max(256, 8 * max_snaps)
// moves (a few more if the last candidate tries several vertices). A settle that refuses every
// move keeps the snaps from ending the pass first.
TEST(ErrorSnap, APassMeasuresABoundedNumberOfMoves) {
  Scene s{preprocess(test::fanned_double_cone(4096), {}, "double cone"), {}};
  s.mesh = test::relaxed_mesh(s.reference, 400);
  std::vector<std::uint8_t> snapped(s.mesh.mesh.vertices_size(), 0);
  relaxation::WorkerPool pool(1);
  const auto refuse = [&](Index v, const SurfacePoint& old_ref, const Vec3& old_position) {
    s.mesh.refs[v] = old_ref;
    s.mesh.positions[v] = old_position;
    return false;
  };
  const relaxation::SnapStats stats = relaxation::snap_far_points(
      s.mesh, s.reference, all_free(s.mesh), snapped, kRatio, 10, kAngle, kGain, refuse, pool);
  EXPECT_GT(stats.candidates, 2000u);  // far more candidates than the pass may measure
  EXPECT_GE(stats.tries, 256u);
  EXPECT_LE(stats.tries, 256u + 5u);
  EXPECT_EQ(stats.undone, stats.tries);
}

TEST(ErrorSnap, RefusingSettleLeavesTheMeshUnchanged) {
  Scene s = relaxed_spiky_sphere();
  const EvolvingMesh before = s.mesh;
  std::vector<std::uint8_t> snapped(s.mesh.mesh.vertices_size(), 0);
  relaxation::WorkerPool pool(1);
  std::size_t calls = 0;
  const auto refuse = [&](Index v, const SurfacePoint& old_ref, const Vec3& old_position) {
    ++calls;
    s.mesh.refs[v] = old_ref;
    s.mesh.positions[v] = old_position;
    return false;
  };
  const relaxation::SnapStats stats = relaxation::snap_far_points(
      s.mesh, s.reference, all_free(s.mesh), snapped, kRatio, 1000, kAngle, kGain, refuse, pool);
  EXPECT_GT(calls, 0u);
  EXPECT_EQ(stats.undone, calls);
  EXPECT_EQ(stats.snapped, 0u);
  EXPECT_EQ(std::count(snapped.begin(), snapped.end(), 1), 0);
  EXPECT_EQ(s.mesh.positions, before.positions);
}

TEST(ErrorSnap, SameResultForAnyThreadCount) {
  Scene one = relaxed_spiky_sphere();
  Scene two = relaxed_spiky_sphere();
  ASSERT_EQ(one.mesh.positions, two.mesh.positions);
  std::vector<std::uint8_t> snapped_one(one.mesh.mesh.vertices_size(), 0), snapped_two = snapped_one;
  relaxation::WorkerPool pool_one(1), pool_two(2);
  relaxation::snap_far_points(one.mesh, one.reference, all_free(one.mesh), snapped_one, kRatio, 1000, kAngle,
                              kGain, {}, pool_one);
  relaxation::snap_far_points(two.mesh, two.reference, all_free(two.mesh), snapped_two, kRatio, 1000, kAngle,
                              kGain, {}, pool_two);
  EXPECT_EQ(snapped_one, snapped_two);
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
}

TEST(ErrorSnap, ProbeSeesNoIncreaseForAMoveInPlace) {
  Scene s = relaxed_spiky_sphere();
  relaxation::ErrorProbe probe(s.reference);
  for (Index v = 0; v < s.mesh.mesh.vertices_size(); v += 37)
    EXPECT_EQ(probe.worst_increase(s.mesh, v, s.mesh.positions[v], s.mesh.refs[v].face), 0.0);
}

// On a pool the probe measures large regions in two halves; the value must be the same bits.
TEST(ErrorSnap, ProbeGivesTheSameOnAPool) {
  Scene s = relaxed_spiky_sphere();
  relaxation::WorkerPool pool(2);
  relaxation::ErrorProbe serial(s.reference), parallel(s.reference, &pool);
  int increases = 0;
  const HalfedgeMesh& m = s.mesh.mesh;
  for (Index v = 0; v < m.vertices_size(); v += 7) {
    // v moved onto each neighbour in turn: far enough to take input vertices farther away.
    m.for_each_outgoing(v, [&](Index h) {
      const Index u = m.to_vertex(h);
      const double a = serial.worst_increase(s.mesh, v, s.mesh.positions[u], s.mesh.refs[u].face);
      const double b = parallel.worst_increase(s.mesh, v, s.mesh.positions[u], s.mesh.refs[u].face);
      EXPECT_EQ(a, b) << "vertex " << v << " onto " << u;
      if (a > 0.0) ++increases;
    });
  }
  EXPECT_GT(increases, 100);
}

TEST(ErrorSnap, RelaxWithSnapBringsTheTipsCloser) {
  Scene s{preprocess(spiky_sphere(), {}, "spiky sphere"), {}};
  ResampleOptions resample_options;
  resample_options.target_vertices = 600;
  EvolvingMesh start = resample(s.reference, resample_options);
  RelaxOptions options;
  options.threads = 1;
  EvolvingMesh off = start;
  relax(off, s.reference, options);
  options.snap_far_ratio = kRatio;
  options.snap_min_angle_deg = 30.0;
  EvolvingMesh on = start;
  const RelaxStats stats = relax(on, s.reference, options);
  EXPECT_GT(stats.snapped, 0u);
  const std::vector<double> d_off = distances(off, s.reference), d_on = distances(on, s.reference);
  EXPECT_LT(*std::max_element(d_on.begin(), d_on.end()), *std::max_element(d_off.begin(), d_off.end()));
  EXPECT_EQ(on.mesh.num_vertices(), off.mesh.num_vertices());
  EXPECT_EQ(on.mesh.num_faces(), off.mesh.num_faces());
}

TEST(ErrorSnap, OptionsAreValidated) {
  Scene s = relaxed_spiky_sphere();
  RelaxOptions options;
  options.iterations = 1;
  options.snap_far_ratio = -1.0;
  EXPECT_ANY_THROW(relax(s.mesh, s.reference, options));
  options.snap_far_ratio = 0.25;
  options.snap_min_angle_deg = 60.0;
  EXPECT_ANY_THROW(relax(s.mesh, s.reference, options));
  options.snap_min_angle_deg = 35.0;
  options.snap_gain = 0.0;
  EXPECT_ANY_THROW(relax(s.mesh, s.reference, options));
}

}  // namespace
}  // namespace isoremesh
