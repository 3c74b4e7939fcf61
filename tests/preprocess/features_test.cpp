#include "preprocess/features.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "isoremesh/errors.h"
#include "isoremesh/features.h"
#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"

namespace isoremesh {
namespace {

FeatureSkeleton skeleton_of(const TriangleMesh& mesh, double angle, double corner_angle = -1.0) {
  PreprocessOptions options;
  options.features.angle_deg = angle;
  options.features.corner_angle_deg = corner_angle;
  return preprocess(mesh, options).skeleton;
}

// Every feature edge lies in exactly one backbone; open ones end at corners, closed ones have none.
void expect_consistent(const ReferenceMesh& r) {
  const FeatureSkeleton& s = r.skeleton;
  std::set<Index> corners(s.corners.begin(), s.corners.end());
  std::set<std::pair<Index, Index>> seen;
  std::size_t edges = 0;
  for (const Backbone& b : s.backbones) {
    ASSERT_EQ(b.edges.size(), b.closed ? b.vertices.size() : b.vertices.size() - 1);
    for (std::size_t k = 0; k < b.edges.size(); ++k) {
      const Index u = b.vertices[k];
      const Index w = b.vertices[(k + 1) % b.vertices.size()];
      const Index fe = b.edges[k];
      const Triangle& t = r.faces[face_of(fe)];
      const Index p = t[static_cast<std::size_t>(edge_of(fe))],
                  q = t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)];
      EXPECT_TRUE((p == u && q == w) || (p == w && q == u));
      EXPECT_TRUE(r.is_feature_edge(fe));
      EXPECT_TRUE(seen.insert({std::min(u, w), std::max(u, w)}).second) << "edge in two backbones";
      ++edges;
    }
    if (b.closed) {
      for (Index v : b.vertices) EXPECT_EQ(corners.count(v), 0u);
    } else {
      EXPECT_EQ(corners.count(b.vertices.front()), 1u);
      EXPECT_EQ(corners.count(b.vertices.back()), 1u);
      for (std::size_t k = 1; k + 1 < b.vertices.size(); ++k) EXPECT_EQ(corners.count(b.vertices[k]), 0u);
    }
  }
  EXPECT_EQ(edges, s.feature_edges);
}

TEST(Skeleton, Cube) {
  for (int n : {1, 3}) {
    PreprocessOptions options;
    options.features.angle_deg = 40.0;
    const ReferenceMesh r = preprocess(shapes::cube(n), options);
    EXPECT_EQ(r.skeleton.backbones.size(), 12u);
    EXPECT_EQ(r.skeleton.open_backbones, 12u);
    EXPECT_EQ(r.skeleton.corners.size(), 8u);
    EXPECT_EQ(r.skeleton.feature_edges, static_cast<std::size_t>(12 * n));
    expect_consistent(r);
  }
}

TEST(Skeleton, CylindersAndPlate) {
  const auto capped = skeleton_of(shapes::capped_cylinder(1.0, 2.0, 32, 8, 4), 40.0);
  EXPECT_EQ(capped.backbones.size(), 2u);
  EXPECT_EQ(capped.open_backbones, 0u);
  EXPECT_TRUE(capped.corners.empty());
  const auto open = skeleton_of(shapes::open_cylinder(1.0, 2.0, 32, 8), -1.0);  // boundary only
  EXPECT_EQ(open.backbones.size(), 2u);
  EXPECT_EQ(open.open_backbones, 0u);
  const auto plate = skeleton_of(shapes::plane_with_hole(1.0, 0.25, 16), -1.0);
  EXPECT_EQ(plate.backbones.size(), 2u);
  EXPECT_EQ(plate.open_backbones, 0u);
  const auto turned = skeleton_of(shapes::plane_with_hole(1.0, 0.25, 16), -1.0, 45.0);
  EXPECT_EQ(turned.open_backbones, 4u);
  EXPECT_EQ(turned.backbones.size(), 5u);
  EXPECT_EQ(turned.corners.size(), 4u);
  PreprocessOptions options;
  expect_consistent(preprocess(shapes::plane_with_hole(1.0, 0.25, 16), options));
}

// A flat strip ending in a sharp tip: its boundary turns by about 169° at the tip (inside angle
// 11.4°) and by 90° at the two far corners. With a corner angle of 60°, all three become corners;
// with a minimum sector of 30°, the tip does not (no triangle there could keep a good angle).
TEST(Skeleton, NarrowWedgesDoNotBecomeCorners) {
  TriangleMesh strip;
  strip.positions = {{0, 0, 0}, {1, -0.1, 0}, {1, 0.1, 0}, {2, -0.1, 0}, {2, 0.1, 0}};
  strip.faces = {{0, 1, 2}, {1, 3, 2}, {2, 3, 4}};
  auto corners_at = [&](double min_sector) {
    PreprocessOptions options;
    options.features.corner_angle_deg = 60.0;
    options.features.corner_min_sector_deg = min_sector;
    const ReferenceMesh r = preprocess(strip, options);
    std::set<std::pair<double, double>> at;
    for (Index c : r.skeleton.corners) at.insert({r.positions[c].x, r.positions[c].y});
    return at;
  };
  const std::set<std::pair<double, double>> far{{2.0, -0.1}, {2.0, 0.1}};
  std::set<std::pair<double, double>> all = far;
  all.insert({0.0, 0.0});
  EXPECT_EQ(corners_at(0.0), all);
  EXPECT_EQ(corners_at(30.0), far);
  EXPECT_EQ(corners_at(10.0), all);  // the tip's 11.4° wedge is wide enough for 10°
}

TEST(Skeleton, SmoothSurfaceHasNoFeatures) {
  const auto s = skeleton_of(shapes::icosphere(3), 40.0);
  EXPECT_TRUE(s.backbones.empty());
  EXPECT_TRUE(s.corners.empty());
}

TEST(Features, UserEdgesAreValidated) {
  const TriangleMesh mesh = shapes::icosphere(1);
  PreprocessOptions options;
  options.features.user_edges = {{mesh.faces[0][0], mesh.faces[0][1]}};
  const ReferenceMesh r = preprocess(mesh, options);
  EXPECT_EQ(r.skeleton.feature_edges, 1u);
  EXPECT_EQ(r.skeleton.corners.size(), 2u);  // a dangling edge: both ends are corners
  options.features.user_edges = {{0, 0}};
  EXPECT_THROW(preprocess(mesh, options), InvalidInput);
  Index far = 0;
  for (Index v = 1; v < mesh.positions.size(); ++v)
    if (distance(mesh.positions[v], mesh.positions[0]) > distance(mesh.positions[far], mesh.positions[0]))
      far = v;
  options.features.user_edges = {{0, far}};
  try {
    preprocess(mesh, options);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(fmt::format("(0, {})", far)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace isoremesh

namespace isoremesh {
namespace {

// feature_edge_distance against known answers: the farthest point of the `from` lines from the
// nearest `to` line, sampled finely along each `from` edge.
TEST(FeatureEdgeDistance, KnownAnswers) {
  // `to`: the unit segment on the x axis in ten edges, and a far-off edge at x = 10.
  TriangleMesh to;
  for (int i = 0; i <= 10; ++i) to.positions.push_back({0.1 * i, 0.0, 0.0});
  to.positions.push_back({10.0, 0.0, 0.0});
  to.positions.push_back({10.0, 1.0, 0.0});
  FeatureEdgeList to_edges;
  for (Index i = 0; i < 10; ++i) to_edges.push_back({i, i + 1});
  to_edges.push_back({11, 12});

  TriangleMesh from;
  from.positions = {{0.0, 0.5, 0.0}, {1.0, 0.5, 0.0}, {0.5, 0.0, 0.0}, {2.0, 0.0, 0.0}, {9.0, 0.5, 0.0}};
  // Parallel at height 0.5: 0.5 everywhere.
  EXPECT_NEAR(feature_edge_distance(from, {{0, 1}}, to, to_edges), 0.5, 1e-12);
  // Along the axis past its end: 1.0 at (2, 0, 0).
  EXPECT_NEAR(feature_edge_distance(from, {{2, 3}}, to, to_edges), 1.0, 1e-12);
  // A point next to the far-off edge is measured to it (1.0 away), not to the unit segment.
  EXPECT_NEAR(feature_edge_distance(from, {{4, 4}}, to, to_edges), 1.0, 1e-12);
  // The worst over several edges; none against none is 0, some against none infinite.
  EXPECT_NEAR(feature_edge_distance(from, {{0, 1}, {2, 3}}, to, to_edges), 1.0, 1e-12);
  EXPECT_EQ(feature_edge_distance(from, {}, to, {}), 0.0);
  EXPECT_EQ(feature_edge_distance(from, {{0, 1}}, to, {}), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace isoremesh
