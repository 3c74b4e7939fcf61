#include "preprocess/preprocess.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>

#include "isoremesh/shapes.h"
#include "mesh/rng.h"
#include "support/double_cone.h"

namespace isoremesh {
namespace {

// FIFO vertex cache misses per triangle for a face order.
double fifo_miss_ratio(const std::vector<Triangle>& faces, std::size_t cache_size) {
  std::deque<Index> cache;
  std::size_t misses = 0;
  for (const auto& t : faces)
    for (Index v : t) {
      if (std::find(cache.begin(), cache.end(), v) != cache.end()) continue;
      ++misses;
      cache.push_back(v);
      if (cache.size() > cache_size) cache.pop_front();
    }
  return static_cast<double>(misses) / static_cast<double>(faces.size());
}

TEST(Normals, CubeCornerIsDiagonalForAnyTriangulation) {
  for (int k : {1, 2, 5}) {
    ReferenceMesh r = ReferenceMesh::build(shapes::cube(k));
    compute_vertex_normals(r);
    Index corner = 0;
    for (Index v = 0; v < r.num_vertices(); ++v) {
      const Vec3& p = r.positions[v];
      const Vec3& q = r.positions[corner];
      if (p.x + p.y + p.z > q.x + q.y + q.z) corner = v;
    }
    const Vec3 expected = normalized(Vec3{1, 1, 1});
    EXPECT_NEAR(norm(r.vertex_normals[corner] - expected), 0.0, 1e-12) << "subdivisions " << k;
  }
}

TEST(Normals, PlanarPatchAndFaceSplitInvariance) {
  TriangleMesh plane = shapes::skinny_plane(32);
  ReferenceMesh r = ReferenceMesh::build(plane);
  compute_vertex_normals(r);
  const Vec3 n0 = r.face_normals[0];
  for (const Vec3& n : r.vertex_normals) EXPECT_NEAR(norm(n - n0), 0.0, 1e-12);

  // Split a face incident to a curved-surface vertex 1 -> 3: its normal must not change.
  TriangleMesh sphere = shapes::icosphere(2);
  ReferenceMesh before = ReferenceMesh::build(sphere);
  compute_vertex_normals(before);
  const Triangle t = sphere.faces[0];
  const Index c = static_cast<Index>(sphere.positions.size());
  sphere.positions.push_back((sphere.positions[t[0]] + sphere.positions[t[1]] + sphere.positions[t[2]]) /
                             3.0);
  sphere.faces[0] = {t[0], t[1], c};
  sphere.faces.push_back({t[1], t[2], c});
  sphere.faces.push_back({t[2], t[0], c});
  ReferenceMesh after = ReferenceMesh::build(sphere);
  compute_vertex_normals(after);
  for (Index v : t) EXPECT_NEAR(norm(after.vertex_normals[v] - before.vertex_normals[v]), 0.0, 1e-12);
}

// input_face / input_vertex are bijections and every face keeps its vertex cycle.
void expect_faithful_permutation(const TriangleMesh& mesh, const ReferenceMesh& r) {
  ASSERT_EQ(r.num_faces(), mesh.faces.size());
  std::set<Index> faces(r.input_face.begin(), r.input_face.end());
  std::set<Index> vertices(r.input_vertex.begin(), r.input_vertex.end());
  EXPECT_EQ(faces.size(), mesh.faces.size());
  EXPECT_EQ(vertices.size(), mesh.positions.size());
  for (Index v = 0; v < r.num_vertices(); ++v) EXPECT_EQ(r.positions[v], mesh.positions[r.input_vertex[v]]);
  for (Index f = 0; f < r.num_faces(); ++f) {
    const Triangle& in = mesh.faces[r.input_face[f]];
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(r.input_vertex[r.faces[f][i]], in[i]);
  }
}

TEST(Ordering, PermutesConsistentlyAndImprovesLocality) {
  TriangleMesh mesh = shapes::uv_torus(1.0, 0.4, 80, 40);
  // Shuffle the faces so that the input order has poor locality.
  Rng rng(3);
  for (std::size_t i = mesh.faces.size() - 1; i > 0; --i)
    std::swap(mesh.faces[i], mesh.faces[rng.below(i + 1)]);
  ReferenceMesh r = ReferenceMesh::build(mesh);
  const std::vector<Triangle> shuffled = r.faces;
  reorder_for_locality(r, 24);
  expect_faithful_permutation(mesh, r);
  // Adjacency stays symmetric after the permutation.
  for (Index fe = 0; fe < r.across.size(); ++fe) {
    ASSERT_NE(r.across[fe], kInvalidIndex);
    EXPECT_EQ(r.across[r.across[fe]], fe);
  }
  // First appearance: vertex ids increase along the face order.
  Index next_new = 0;
  for (const auto& t : r.faces)
    for (Index v : t) {
      EXPECT_LE(v, next_new);
      if (v == next_new) ++next_new;
    }
  EXPECT_LT(fifo_miss_ratio(r.faces, 24), 0.8 * fifo_miss_ratio(shuffled, 24));
}

// Vertex 0, the apex of the first fan, is the smallest vertex of its 3000 faces: they are matched
// back to the input within one bucket of 3000 (by bisection), and the permutation stays faithful.
TEST(Ordering, PermutesFansAroundTheSmallestVertex) {
  const TriangleMesh cones = test::fanned_double_cone(3000);
  ReferenceMesh r = ReferenceMesh::build(cones);
  reorder_for_locality(r, 24);
  expect_faithful_permutation(cones, r);
}

TEST(Ordering, LocalityVertexOrderIsAPermutation) {
  const TriangleMesh mesh = shapes::icosphere(3);
  const auto order = locality_vertex_order(mesh.faces, static_cast<Index>(mesh.positions.size()));
  std::set<Index> unique(order.begin(), order.end());
  EXPECT_EQ(unique.size(), mesh.positions.size());
  EXPECT_EQ(order.size(), mesh.positions.size());
}

TEST(Preprocess, SecondThreadGivesTheSameReferenceMesh) {
  // The vertex normals computed on a second thread (with features, curvature density and
  // slicing, which moves them after the slice) leave every array bit for bit as on one thread.
  for (const bool slice : {false, true}) {
    const TriangleMesh mesh = shapes::cube(4);
    PreprocessOptions one;
    one.features.angle_deg = 40.0;
    one.density.mode = DensityMode::curvature;
    if (slice) one.slice.spacing = 0.3;
    PreprocessOptions two = one;
    two.threads = 2;
    const ReferenceMesh a = preprocess(mesh, one);
    const ReferenceMesh b = preprocess(mesh, two);
    ASSERT_EQ(a.num_vertices(), b.num_vertices());
    if (slice) {
      EXPECT_GT(a.num_vertices(), mesh.num_vertices());  // the slice did cut
    }
    EXPECT_EQ(a.faces, b.faces);
    EXPECT_EQ(a.across, b.across);
    EXPECT_EQ(a.feature, b.feature);
    EXPECT_EQ(a.density, b.density);
    EXPECT_EQ(a.input_vertex, b.input_vertex);
    ASSERT_EQ(a.vertex_normals.size(), b.vertex_normals.size());
    for (Index v = 0; v < a.num_vertices(); ++v) {
      EXPECT_EQ(a.positions[v], b.positions[v]);
      EXPECT_EQ(a.vertex_normals[v], b.vertex_normals[v]) << "vertex " << v;
    }
  }
}

}  // namespace
}  // namespace isoremesh
