// MeshBvh (relax/mesh_bvh.h): E's BVH is refitted while E keeps its faces (moves and flips) and
// answers like a BVH built anew.
#include "relax/mesh_bvh.h"

#include <gtest/gtest.h>

#include "isoremesh/shapes.h"
#include "mesh/rng.h"
#include "preprocess/preprocess.h"
#include "support/spiky_sphere.h"

namespace isoremesh {
namespace {

TEST(MeshBvh, RefitsWhileTheFacesStayAndAnswersLikeANewBuild) {
  const ReferenceMesh reference = preprocess(shapes::icosphere(3), {}, "icosphere");
  EvolvingMesh e = test::relaxed_mesh(reference, 300);
  relaxation::MeshBvh index;
  index.update(e);
  EXPECT_EQ(index.builds(), 1U);
  EXPECT_EQ(index.refits(), 0U);

  // Move every vertex and flip some edges: the same faces with other corners.
  Rng rng(3);
  for (Vec3& p : e.positions) p = 1.1 * p + Vec3{0.01 * rng.uniform(), 0.0, 0.0};
  std::size_t flips = 0;
  for (Index h = 0; h < e.mesh.halfedges_size() && flips < 20; h += 14)
    if (!e.mesh.is_deleted_halfedge(h) && !e.mesh.is_boundary_edge(h) && e.mesh.is_flip_ok(h)) {
      e.mesh.flip(h);
      ++flips;
    }
  ASSERT_GT(flips, 0U);
  index.update(e);
  EXPECT_EQ(index.builds(), 1U);
  EXPECT_EQ(index.refits(), 1U);

  const TriangleBvh fresh(e.to_triangle_mesh());
  for (int k = 0; k < 200; ++k) {
    const Vec3 p{2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0};
    const TriangleBvh::Hit hit = index.bvh().closest(p);
    EXPECT_DOUBLE_EQ(hit.distance, fresh.closest(p).distance);
    // Its face is E's face face_of_triangle()[hit.face], whose corners hold the point.
    const auto t = e.mesh.face_vertices(index.face_of_triangle()[hit.face]);
    EXPECT_NEAR(distance(hit.point, closest_point_on_triangle(hit.point, e.positions[t[0]], e.positions[t[1]],
                                                              e.positions[t[2]])),
                0.0, 1e-14);
  }
}

}  // namespace
}  // namespace isoremesh
