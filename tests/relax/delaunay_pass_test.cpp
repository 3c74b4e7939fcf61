// Delaunay restoration between Lloyd iterations (delaunay_pass.h, ALGORITHM.md §8.3, §13): on
// random non-Delaunay triangulations of a plane and a sphere it leaves no flippable
// non-Delaunay edge, keeps features and the face count, reports its flips, agrees with the mesh
// stage's restore_delaunay on what is Delaunay, and gives the same mesh for any thread count.
#include "relax/delaunay_pass.h"

#include <gtest/gtest.h>

#include <cmath>

#include "isoremesh/shapes.h"
#include "mesh/delaunay_flips.h"
#include "mesh/rng.h"
#include "relax_test_meshes.h"

namespace isoremesh {
namespace {

using relaxation::FlipScratch;
using relaxation::WorkerPool;

// Angles opposite to the edge of h sum to more than π (by more than 1e-9 rad), and the edge
// could be flipped.
bool flippable_non_delaunay(const HalfedgeMesh& m, const std::vector<Vec3>& p, Index h) {
  if (m.is_boundary_edge(h) || m.is_feature_edge(h) || !m.is_flip_ok(h)) return false;
  const Index o = HalfedgeMesh::opposite(h);
  const Vec3 a = p[m.from_vertex(h)], b = p[m.to_vertex(h)];
  const Vec3 c = p[m.to_vertex(m.next(h))], d = p[m.to_vertex(m.next(o))];
  auto angle = [](const Vec3& u, const Vec3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)); };
  const double sum = angle(a - c, b - c) + angle(b - d, a - d);
  if (!(sum > std::numbers::pi + 1e-9)) return false;
  // restore_delaunay also refuses flips that would fold the quad.
  const Vec3 n_old = cross(b - a, c - a) + cross(a - b, d - b);
  const Vec3 n1 = cross(d - c, b - c), n2 = cross(c - d, a - d);
  return dot(n1, n_old) > 0.0 && dot(n2, n_old) > 0.0 && dot(n1, n2) > 0.0;
}

int count_flippable(const HalfedgeMesh& m, const std::vector<Vec3>& p) {
  int n = 0;
  for (Index h = 0; h < m.halfedges_size(); h += 2)
    if (!m.is_deleted_halfedge(h) && flippable_non_delaunay(m, p, h)) ++n;
  return n;
}

// Random legal flips: a bad starting triangulation of the same vertices.
void scramble(HalfedgeMesh& m, const std::vector<Vec3>& p, Rng& rng, int flips) {
  for (int k = 0; k < flips; ++k) {
    const Index h = 2 * static_cast<Index>(rng.below(m.halfedges_size() / 2));
    if (m.is_boundary_edge(h) || m.is_feature_edge(h) || !m.is_flip_ok(h)) continue;
    const Index o = HalfedgeMesh::opposite(h);
    const Vec3 a = p[m.from_vertex(h)], b = p[m.to_vertex(h)];
    const Vec3 c = p[m.to_vertex(m.next(h))], d = p[m.to_vertex(m.next(o))];
    const Vec3 n_old = cross(b - a, c - a) + cross(a - b, d - b);
    if (dot(cross(d - c, b - c), n_old) > 0.0 && dot(cross(c - d, a - d), n_old) > 0.0) m.flip(h);
  }
}

struct Case {
  HalfedgeMesh mesh;
  std::vector<Vec3> positions;
};

Case plane_case(std::uint64_t seed) {
  Rng rng(seed);
  const TriangleMesh plane = test::grid_plane(30, 0.35, rng, true);
  Case c{HalfedgeMesh(static_cast<Index>(plane.positions.size()), plane.faces), plane.positions};
  scramble(c.mesh, c.positions, rng, 3000);
  return c;
}

Case sphere_case(std::uint64_t seed) {
  Rng rng(seed);
  TriangleMesh sphere = shapes::icosphere(4, 1.0);
  // Break the icosphere's symmetry (its many cocircular quads) while staying on the sphere.
  for (Vec3& p : sphere.positions)
    p = normalized(p + 0.01 * Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5});
  Case c{HalfedgeMesh(static_cast<Index>(sphere.positions.size()), sphere.faces), sphere.positions};
  scramble(c.mesh, c.positions, rng, 2000);
  return c;
}

TEST(DelaunayPass, LeavesNoFlippableNonDelaunayEdge) {
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    for (Case c : {plane_case(seed), sphere_case(seed)}) {
      ASSERT_GT(count_flippable(c.mesh, c.positions), 50);
      const Index faces = c.mesh.num_faces();
      WorkerPool pool(2);
      FlipScratch scratch;
      std::vector<Index> flipped;
      const std::size_t flips = restore_delaunay_parallel(c.mesh, c.positions, pool, scratch, &flipped);
      EXPECT_GT(flips, 50U);
      EXPECT_EQ(flipped.size(), flips);
      EXPECT_EQ(c.mesh.num_faces(), faces);
      EXPECT_TRUE(c.mesh.check().empty()) << c.mesh.check();
      EXPECT_EQ(count_flippable(c.mesh, c.positions), 0);
      // Each reported half-edge is a current edge.
      for (Index h : flipped) EXPECT_FALSE(c.mesh.is_deleted_halfedge(h));
      // A second call finds nothing to do.
      EXPECT_EQ(restore_delaunay_parallel(c.mesh, c.positions, pool, scratch), 0U);
    }
  }
}

TEST(DelaunayPass, AgreesWithRestoreDelaunay) {
  Case a = sphere_case(9);
  Case b = a;
  WorkerPool pool(2);
  FlipScratch scratch;
  restore_delaunay_parallel(a.mesh, a.positions, pool, scratch);
  restore_delaunay(b.mesh, b.positions);
  EXPECT_EQ(count_flippable(a.mesh, a.positions), 0);
  EXPECT_EQ(count_flippable(b.mesh, b.positions), 0);
  // Points on a sphere in general position have one Delaunay triangulation.
  auto sorted = [](const HalfedgeMesh& m) {
    std::vector<Triangle> t = m.triangles();
    for (Triangle& f : t) std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    std::sort(t.begin(), t.end());
    return t;
  };
  EXPECT_EQ(sorted(a.mesh), sorted(b.mesh));
}

TEST(DelaunayPass, FeatureEdgesAreNeverFlipped) {
  Case c = plane_case(4);
  int features = 0;
  for (Index h = 0; h < c.mesh.halfedges_size(); h += 2)
    if (h % 6 == 0 && !c.mesh.is_boundary_edge(h)) {
      c.mesh.set_feature_edge(h, true);
      ++features;
    }
  std::vector<std::array<Index, 2>> before;
  for (Index h = 0; h < c.mesh.halfedges_size(); h += 2)
    if (c.mesh.is_feature_edge(h)) before.push_back({c.mesh.from_vertex(h), c.mesh.to_vertex(h)});
  WorkerPool pool(2);
  FlipScratch scratch;
  EXPECT_GT(restore_delaunay_parallel(c.mesh, c.positions, pool, scratch), 0U);
  for (const auto& e : before) {
    const Index h = c.mesh.find_halfedge(e[0], e[1]);
    ASSERT_NE(h, HalfedgeMesh::kInvalid);
    EXPECT_TRUE(c.mesh.is_feature_edge(h));
  }
  EXPECT_GT(features, 100);
}

TEST(DelaunayPass, ThreadCountDoesNotChangeTheResult) {
  std::vector<std::vector<Triangle>> results;
  for (int threads : {1, 2, 3}) {
    Case c = plane_case(5);
    WorkerPool pool(threads);
    FlipScratch scratch;
    restore_delaunay_parallel(c.mesh, c.positions, pool, scratch);
    results.push_back(c.mesh.triangles());
  }
  EXPECT_EQ(results[1], results[0]);
  EXPECT_EQ(results[2], results[0]);
}

}  // namespace
}  // namespace isoremesh
