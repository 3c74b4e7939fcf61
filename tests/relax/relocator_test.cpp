// The trace relocator (ALGORITHM.md §10.2): on a plane the relocated point is exactly the target
// Σ β_k p_k of the evolving triangle; a barrier right at the start blocks the move.
#include "relax/relocator.h"

#include <gtest/gtest.h>

#include "relax_test_meshes.h"

namespace isoremesh {
namespace {

using relaxation::make_relocator;
using relaxation::RelocationRequest;
using relaxation::RelocationStatus;

TEST(TraceRelocator, PlanarTargetIsTheChordalPoint) {
  Rng rng(6);
  const test::Placement place;
  const ReferenceMesh r = ReferenceMesh::build(test::placed(test::grid_plane(12, 0.3, rng, true), place));
  const auto relocator = make_relocator(RelocationMethod::trace, r);
  int tested = 0;
  for (int k = 0; k < 500; ++k) {
    // An evolving triangle (v, a, b) around a random v, well inside the square.
    const double x = 0.3 + 0.4 * rng.uniform(), y = 0.3 + 0.4 * rng.uniform();
    const double s = 0.1 + 0.1 * rng.uniform();
    RelocationRequest q;
    const Vec3 pts[3] = {place({x, y, 0}), place({x + s, y - 0.3 * s, 0}), place({x + 0.2 * s, y + s, 0})};
    for (int i = 0; i < 3; ++i) {
      q.refs[static_cast<std::size_t>(i)] = test::locate(r, pts[i]);
      q.positions[static_cast<std::size_t>(i)] = r.point(q.refs[static_cast<std::size_t>(i)]);
    }
    double b1 = rng.uniform(), b2 = rng.uniform();
    if (b1 + b2 > 1.0) {
      b1 = 1.0 - b1;
      b2 = 1.0 - b2;
    }
    q.beta = {1.0 - b1 - b2, b1, b2};
    const Vec3 target = q.beta[0] * q.positions[0] + q.beta[1] * q.positions[1] + q.beta[2] * q.positions[2];
    q.planar_length = distance(target, q.positions[0]);  // the polar map is isometric on a plane
    const auto moved = relocator->relocate(q);
    ASSERT_EQ(moved.status, RelocationStatus::moved);
    EXPECT_FALSE(moved.hit_barrier);
    EXPECT_LT(distance(r.point(moved.point), target), 1e-12);
    ++tested;
  }
  EXPECT_EQ(tested, 500);
}

TEST(TraceRelocator, BarrierAtTheStartBlocks) {
  Rng rng(6);
  const ReferenceMesh r = ReferenceMesh::build(test::grid_plane(4, 0.0, rng, false));
  const auto relocator = make_relocator(RelocationMethod::trace, r);
  // Start on the boundary edge y = 0 and head out of the square.
  RelocationRequest q;
  q.refs[0] = test::locate(r, {0.6, 0.0, 0.0});
  q.refs[1] = test::locate(r, {0.8, -0.0, 0.0});
  q.refs[2] = test::locate(r, {0.7, 0.2, 0.0});
  for (int i = 0; i < 3; ++i)
    q.positions[static_cast<std::size_t>(i)] = r.point(q.refs[static_cast<std::size_t>(i)]);
  q.positions[1] = {0.8, -0.3, 0.0};  // pretend the target lies outside R
  q.beta = {0.5, 0.5, 0.0};
  q.planar_length = 0.1;
  const auto blocked = relocator->relocate(q);
  EXPECT_EQ(blocked.status, RelocationStatus::blocked);
  EXPECT_TRUE(blocked.hit_barrier);
  EXPECT_EQ(blocked.point.face, q.refs[0].face);
}

}  // namespace
}  // namespace isoremesh
