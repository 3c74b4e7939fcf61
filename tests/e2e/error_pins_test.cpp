// Error pins (RemeshOptions::pin_far_ratio, src/relax/error_pins.h): uniform relaxation drifts
// vertices off the rim of a blade thinner than the edge length and cuts the rim off. The blade is
// an icosphere squashed to 1 × 0.3 × 0.02: its rim is 0.02 thick against output edges of about
// 0.1. At 500 vertices the farthest input vertex lies 4.8 mean edge lengths from the result
// without pins and 1.3 with them (measured; the bounds below leave room for either).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "isoremesh/errors.h"
#include "isoremesh/metrics.h"
#include "isoremesh/remesh.h"
#include "isoremesh/shapes.h"

namespace isoremesh {
namespace {

TriangleMesh blade() {
  TriangleMesh mesh = shapes::icosphere(4);
  for (Vec3& p : mesh.positions) p = {p.x, 0.3 * p.y, 0.02 * p.z};
  return mesh;
}

double mean_edge_length(const TriangleMesh& mesh) {
  double sum = 0.0;
  for (const Triangle& t : mesh.faces)
    for (int i = 0; i < 3; ++i) sum += norm(mesh.positions[t[(i + 1) % 3]] - mesh.positions[t[i]]);
  return sum / (3.0 * static_cast<double>(mesh.faces.size()));
}

// The largest distance of an input vertex from the result, in mean edge lengths of the result.
double farthest_input_vertex(const TriangleMesh& input, const TriangleMesh& result) {
  const TriangleBvh bvh(result);
  double far = 0.0;
  for (const Vec3& p : input.positions) far = std::max(far, bvh.closest(p).distance);
  return far / mean_edge_length(result);
}

RemeshResult run(const TriangleMesh& input, double ratio, int threads = 0) {
  RemeshOptions options;
  options.target_vertices = 500;
  options.pin_far_ratio = ratio;
  options.threads = threads;
  RemeshResult result = remesh(input, options);
  EXPECT_EQ(result.mesh.num_vertices(), 500u);
  EXPECT_TRUE(same_topology(compute_topology(input), compute_topology(result.mesh)));
  return result;
}

TEST(ErrorPins, KeepTheRimOfAThinBlade) {
  const TriangleMesh input = blade();
  const RemeshResult pinned = run(input, RemeshOptions{}.pin_far_ratio);
  EXPECT_GT(pinned.relax.pinned, 0u);
  EXPECT_LT(farthest_input_vertex(input, pinned.mesh), 2.0);
  // Without pins the rim is cut off: the test shape shows the problem the pins solve.
  const RemeshResult unpinned = run(input, 0.0);
  EXPECT_EQ(unpinned.relax.pinned, 0u);
  EXPECT_GT(farthest_input_vertex(input, unpinned.mesh), 3.0);
}

TEST(ErrorPins, StopAfterAPassWithoutFarPoints) {
  // A round sphere has no part thinner than the edge length: the first pass (at 10% of the
  // iterations) finds nothing and is the last. The blade's rim is still far then.
  const RemeshResult sphere = run(shapes::icosphere(4), RemeshOptions{}.pin_far_ratio);
  EXPECT_EQ(sphere.relax.pinned, 0u);
  EXPECT_EQ(sphere.relax.pin_passes, 1u);
  const RemeshResult blade_result = run(blade(), RemeshOptions{}.pin_far_ratio);
  EXPECT_GE(blade_result.relax.pin_passes, 2u);
  EXPECT_LE(blade_result.relax.pin_passes, 4u);
}

TEST(ErrorPins, SameResultForAnyThreadCount) {
  const TriangleMesh input = blade();
  const RemeshResult one = run(input, RemeshOptions{}.pin_far_ratio, 1);
  const RemeshResult two = run(input, RemeshOptions{}.pin_far_ratio, 2);
  EXPECT_EQ(one.relax.pinned, two.relax.pinned);
  EXPECT_EQ(one.mesh.faces, two.mesh.faces);
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
}

TEST(ErrorPins, RatioMustBeNonNegative) {
  RemeshOptions options;
  options.target_vertices = 100;
  options.pin_far_ratio = -1.0;
  EXPECT_THROW(remesh(shapes::icosphere(2), options), InvalidOptions);
  options.pin_far_ratio = NAN;
  EXPECT_THROW(remesh(shapes::icosphere(2), options), InvalidOptions);
}

}  // namespace
}  // namespace isoremesh
