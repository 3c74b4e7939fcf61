// Vertex removal (resample/vertex_removal.h) at the apex of a wide fan: the star is first thinned
// by spoke flips, then the loop splitter fills the rest. The hole must be filled validly, without
// folds, and without piling the new edges onto one link vertex.
#include "resample/vertex_removal.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace isoremesh {
namespace {

// A flat disk: apex 0 at the centre, the rim 1..k (radius 1, every other rim vertex pulled in to
// `inner` when zigzag, which makes half of the link's corners reflex), and an outer ring so that
// the rim vertices are interior.
EvolvingMesh fan_disk(Index k, double inner) {
  std::vector<Vec3> positions{{0.0, 0.0, 0.0}};
  for (Index i = 0; i < k; ++i) {
    const double a = 2.0 * std::numbers::pi * i / k, r = i % 2 == 0 ? 1.0 : inner;
    positions.push_back({r * std::cos(a), r * std::sin(a), 0.0});
  }
  for (Index i = 0; i < k; ++i) {
    const double a = 2.0 * std::numbers::pi * i / k;
    positions.push_back({1.2 * std::cos(a), 1.2 * std::sin(a), 0.0});
  }
  std::vector<Triangle> faces;
  for (Index i = 0; i < k; ++i) {
    const Index a = 1 + i, b = 1 + (i + 1) % k, c = 1 + k + i, d = 1 + k + (i + 1) % k;
    faces.push_back({0, a, b});
    faces.push_back({a, c, d});
    faces.push_back({a, d, b});
  }
  EvolvingMesh e;
  e.mesh = HalfedgeMesh(static_cast<Index>(positions.size()), faces);
  e.refs.resize(positions.size());
  e.positions = positions;
  e.flags.assign(positions.size(), 0);
  return e;
}

void expect_filled(const EvolvingMesh& e, Index k) {
  const HalfedgeMesh& m = e.mesh;
  EXPECT_EQ(m.check(), "");
  EXPECT_TRUE(m.is_deleted_vertex(0) || m.is_isolated(0));
  // A loop of k vertices takes k - 2 triangles; with the 2k of the outer ring, 3k - 2 in all.
  EXPECT_EQ(m.num_faces(), 3 * k - 2);
  Index most = 0;
  for (Index f = 0; f < m.faces_size(); ++f) {
    if (m.is_deleted_face(f)) continue;
    const auto t = m.face_vertices(f);
    const Vec3 n = cross(e.positions[t[1]] - e.positions[t[0]], e.positions[t[2]] - e.positions[t[0]]);
    EXPECT_GT(n.z, 0.0) << "face " << f << " folds";
  }
  for (Index v = 1; v <= k; ++v) most = std::max(most, m.valence(v));
  // Each sweep of flips adds at most two edges at a rim vertex (~log2(k / 64) sweeps), and the
  // splitter's fill of the last 64-gon at most 61: far fewer than the thousands that flips of
  // neighbouring spokes would pile onto one rim vertex.
  EXPECT_LE(most, 100U);
}

TEST(VertexRemoval, RemovesTheApexOfAWideConvexFan) {
  constexpr Index kRim = 4000;
  EvolvingMesh e = fan_disk(kRim, 1.0);
  ASSERT_TRUE(remove_vertex(e, 0, {0.0, 0.0, 1.0}));
  expect_filled(e, kRim);
}

TEST(VertexRemoval, RemovesTheApexOfAWideZigzagFan) {
  constexpr Index kRim = 4000;
  EvolvingMesh e = fan_disk(kRim, 0.97);
  ASSERT_TRUE(remove_vertex(e, 0));  // the normal from the star
  expect_filled(e, kRim);
}

TEST(VertexRemoval, SmallStarsAreFilledByTheSplitterAlone) {
  // 12 spokes: no flips; the splitter's triangulation of a convex 12-gon.
  EvolvingMesh e = fan_disk(12, 1.0);
  ASSERT_TRUE(remove_vertex(e, 0, {0.0, 0.0, 1.0}));
  expect_filled(e, 12);
}

}  // namespace
}  // namespace isoremesh
