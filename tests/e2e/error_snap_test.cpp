// Error snap (RemeshOptions::snap_far_ratio, src/relax/error_pins.h) through the pipeline: on a
// sphere with six cones, the default snap brings the farthest input vertex closer than without
// it, with the exact vertex count, the input's topology and the same bits for any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "isoremesh/errors.h"
#include "isoremesh/metrics.h"
#include "isoremesh/remesh.h"
#include "isoremesh/shapes.h"
#include "support/spiky_sphere.h"

namespace isoremesh {
namespace {

using test::spiky_sphere;

double farthest_input_vertex(const TriangleMesh& input, const TriangleMesh& result) {
  const TriangleBvh bvh(result);
  double far = 0.0;
  for (const Vec3& p : input.positions) far = std::max(far, bvh.closest(p).distance);
  return far;
}

RemeshResult run(const TriangleMesh& input, double ratio, int threads = 0) {
  RemeshOptions options;
  options.target_vertices = 600;
  options.snap_far_ratio = ratio;
  options.gap_far_ratio = 0.0;  // the snap alone (gap repair moves vertices towards the input too)
  options.threads = threads;
  RemeshResult result = remesh(input, options);
  EXPECT_EQ(result.mesh.num_vertices(), 600u);
  EXPECT_TRUE(same_topology(compute_topology(input), compute_topology(result.mesh)));
  return result;
}

TEST(ErrorSnap, BringsSpikeTipsCloser) {
  const TriangleMesh input = spiky_sphere();
  const RemeshResult snapped = run(input, RemeshOptions{}.snap_far_ratio);
  const RemeshResult plain = run(input, 0.0);
  EXPECT_GT(snapped.relax.snapped, 0u);
  EXPECT_EQ(plain.relax.snapped, 0u);
  EXPECT_LT(farthest_input_vertex(input, snapped.mesh), farthest_input_vertex(input, plain.mesh));
}

TEST(ErrorSnap, SameResultForAnyThreadCount) {
  const TriangleMesh input = spiky_sphere();
  const RemeshResult one = run(input, RemeshOptions{}.snap_far_ratio, 1);
  const RemeshResult two = run(input, RemeshOptions{}.snap_far_ratio, 2);
  EXPECT_EQ(one.relax.snapped, two.relax.snapped);
  EXPECT_EQ(one.mesh.faces, two.mesh.faces);
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
}

TEST(ErrorSnap, OptionsAreChecked) {
  RemeshOptions options;
  options.target_vertices = 100;
  options.snap_far_ratio = -1.0;
  EXPECT_THROW(remesh(shapes::icosphere(2), options), InvalidOptions);
  options.snap_far_ratio = NAN;
  EXPECT_THROW(remesh(shapes::icosphere(2), options), InvalidOptions);
  options.snap_far_ratio = 0.25;
  options.snap_min_angle_deg = 60.0;
  EXPECT_THROW(remesh(shapes::icosphere(2), options), InvalidOptions);
}

}  // namespace
}  // namespace isoremesh
