// Invariants of the whole resampling stage (ALGORITHM.md §8 tests): exact budget, the input's
// topology per component, no old vertex left, valid connectivity, every vertex on R, features
// kept as chains with corners in place.
#include "resample/resample.h"

#include <gtest/gtest.h>

#include <cmath>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "preprocess/preprocess.h"
#include "resample/skeleton_sampling.h"
#include "support/mesh_checks.h"

namespace isoremesh {
namespace {

ReferenceMesh reference_of(const TriangleMesh& mesh, double feature_angle = -1.0) {
  PreprocessOptions options;
  options.features.angle_deg = feature_angle;
  return preprocess(mesh, options);
}

void expect_valid(const ReferenceMesh& r, const EvolvingMesh& e, std::size_t budget) {
  EXPECT_EQ(e.mesh.num_vertices(), budget);
  EXPECT_EQ(e.mesh.check(), "");
  const auto in = testing::soup_topology(r.faces, r.num_vertices());
  const auto out = testing::soup_topology(e.mesh.triangles(), e.mesh.vertices_size());
  EXPECT_TRUE(testing::same_soup_topology(in, out))
      << "components " << in.components << " -> " << out.components << ", euler " << in.euler << " -> "
      << out.euler << ", boundary loops " << in.boundary_loops << " -> " << out.boundary_loops;
  EXPECT_TRUE(out.manifold_oriented);
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    const SurfacePoint& p = e.refs[v];
    ASSERT_LT(p.face, r.num_faces());
    EXPECT_GE(std::min({p.bary[0], p.bary[1], p.bary[2]}), -1e-15);
    EXPECT_NEAR(p.bary[0] + p.bary[1] + p.bary[2], 1.0, 1e-14);
    EXPECT_EQ(e.positions[v], r.point(p)) << "I0 broken at vertex " << v;
    EXPECT_FALSE(e.has(v, kVertexOld) && !e.has(v, kVertexKeep)) << "old vertex " << v << " left";
  }
  for (const auto& t : e.mesh.triangles()) {
    const Vec3 n = cross(e.positions[t[1]] - e.positions[t[0]], e.positions[t[2]] - e.positions[t[0]]);
    EXPECT_GT(norm(n), 0.0) << "zero-area face";
  }
}

EvolvingMesh run(const ReferenceMesh& r, std::size_t budget, std::uint64_t seed = 1,
                 ResampleReport* report = nullptr) {
  ResampleOptions options;
  options.target_vertices = budget;
  options.seed = seed;
  return resample(r, options, report);
}

TEST(Resample, ClosedSurfacesOfSeveralGenera) {
  struct Case {
    const char* name;
    TriangleMesh mesh;
    std::size_t budget;
  };
  std::vector<Case> cases;
  cases.push_back({"icosphere down", shapes::icosphere(4), 800});
  cases.push_back({"icosphere up", shapes::icosphere(2), 1000});
  cases.push_back({"torus", shapes::uv_torus(1.0, 0.35, 60, 30), 700});
  cases.push_back({"genus 3", shapes::genus_surface(3, 40), 1500});
  cases.push_back({"two components", shapes::two_components(), 900});
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const ReferenceMesh r = reference_of(c.mesh);
    ResampleReport report;
    const EvolvingMesh e = run(r, c.budget, 1, &report);
    expect_valid(r, e, c.budget);
    EXPECT_EQ(report.old_vertices_kept, 0u);
  }
}

TEST(Resample, OpenSurfacesKeepTheirBoundaryOnTheInputBoundary) {
  for (const auto& mesh : {shapes::open_cylinder(1.0, 2.0, 48, 16), shapes::disk_with_holes(2, 24)}) {
    const ReferenceMesh r = reference_of(mesh);
    const EvolvingMesh e = run(r, 600);
    expect_valid(r, e, 600);
    for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
      if (!e.mesh.is_boundary_vertex(v)) continue;
      // A boundary vertex lies on a boundary edge of R: one barycentric coordinate is zero and
      // the opposite face edge is a boundary edge (or it is an original vertex).
      const SurfacePoint& p = e.refs[v];
      bool on_boundary = false;
      for (int i = 0; i < 3; ++i)
        if (p.bary[static_cast<std::size_t>((i + 2) % 3)] == 0.0 && r.is_boundary_edge(face_edge(p.face, i)))
          on_boundary = true;
      EXPECT_TRUE(on_boundary || e.has(v, kVertexKeep)) << "boundary vertex " << v << " is off R's boundary";
    }
  }
}

TEST(Resample, CubeKeepsCornersAndCreases) {
  const ReferenceMesh r = reference_of(shapes::cube(8), 40.0);
  ASSERT_EQ(r.skeleton.corners.size(), 8u);
  const EvolvingMesh e = run(r, 1000);
  expect_valid(r, e, 1000);
  std::size_t corners = 0;
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    if (!e.has(v, kVertexCorner)) continue;
    ++corners;
    const Vec3& p = e.positions[v];
    EXPECT_EQ(std::abs(p.x), 1.0);
    EXPECT_EQ(std::abs(p.y), 1.0);
    EXPECT_EQ(std::abs(p.z), 1.0);
    EXPECT_EQ(e.mesh.feature_valence(v), 3);
  }
  EXPECT_EQ(corners, 8u);
  // Every feature vertex lies on a cube edge (two coordinates at +-1) and has feature valence 2
  // (corners: 3); no feature edge leaves the cube's edges.
  for (Index v = 0; v < e.mesh.vertices_size(); ++v) {
    const int phi = e.mesh.feature_valence(v);
    if (phi == 0) continue;
    const Vec3& p = e.positions[v];
    const int at_edge = (std::abs(p.x) == 1.0) + (std::abs(p.y) == 1.0) + (std::abs(p.z) == 1.0);
    EXPECT_GE(at_edge, 2) << "feature vertex " << v << " is not on a crease";
    EXPECT_TRUE(phi == 2 || (phi == 3 && e.has(v, kVertexCorner)));
  }
}

TEST(Resample, DeterministicForASeed) {
  const ReferenceMesh r = reference_of(shapes::uv_torus(1.0, 0.35, 60, 30));
  const EvolvingMesh a = run(r, 500, 7), b = run(r, 500, 7), c = run(r, 500, 8);
  EXPECT_EQ(a.mesh.triangles(), b.mesh.triangles());
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_NE(a.positions, c.positions);
}

TEST(Resample, ImpossibleBudgetIsAnError) {
  const ReferenceMesh r = reference_of(shapes::uv_torus(1.0, 0.35, 30, 15));
  EXPECT_THROW(run(r, 5), InvalidOptions);  // a torus needs 7 vertices
}

TEST(SkeletonSampling, EqualSpacingAlongBackbones) {
  const ReferenceMesh r = reference_of(shapes::cube(5), 40.0);
  ComponentBudget budget;
  budget.component_of_face.assign(r.num_faces(), 0);
  budget.samples = {200};
  budget.feature_samples = {12 * 7};  // 7 per edge of the cube
  budget.corner_samples = {8};
  budget.surface_samples = {200 - 84 - 8};
  const SkeletonSampling s = sample_skeleton(r, budget);
  EXPECT_EQ(s.placed[0], 84u);
  // Along each cube edge (length 2) the samples must be at multiples of 2/8 from the corner.
  std::size_t checked = 0;
  for (Index fe = 0; fe + 1 < s.edge_samples.offsets.size(); ++fe) {
    for (std::size_t k = s.edge_samples.offsets[fe]; k < s.edge_samples.offsets[fe + 1]; ++k) {
      const Triangle& t = r.faces[face_of(fe)];
      const Vec3 a = r.positions[t[static_cast<std::size_t>(edge_of(fe))]];
      const Vec3 b = r.positions[t[static_cast<std::size_t>((edge_of(fe) + 1) % 3)]];
      const Vec3 p = (1.0 - s.edge_samples.t[k]) * a + s.edge_samples.t[k] * b;
      // The coordinate running along the cube edge is the one not at +-1.
      for (int c = 0; c < 3; ++c) {
        if (std::abs(std::abs(p[c]) - 1.0) < 1e-12) continue;
        const double steps = (p[c] + 1.0) / 0.25;
        EXPECT_NEAR(steps, std::round(steps), 1e-9);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 84u);
}

}  // namespace
}  // namespace isoremesh
