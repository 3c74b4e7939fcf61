// End-to-end runs on the real meshes of ../shared/meshes (skipped when absent): the guarantees
// (exact count, the input's topology, every vertex on the input, corners and boundaries kept)
// and quality thresholds on the paper's models and the corpus' CAD, boundary and
// multi-component meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "isoremesh/features.h"
#include "isoremesh/io.h"
#include "isoremesh/metrics.h"
#include "isoremesh/remesh.h"
#include "isoremesh/validate.h"

namespace isoremesh {
namespace {

std::filesystem::path mesh_path(const std::string& name) {
  return std::filesystem::path(ISOREMESH_SHARED_DIR) / "meshes" / name;
}

struct Case {
  std::string file;
  std::size_t vertices;
  double feature_angle = -1.0;
  double min_avg_angle = 0.0;  // Table 1's Avg∠ lower bound
  double min_angle = 0.0;      // Table 1's Min∠ lower bound
  double max_share_below_30 = 1.0;
  //! One-sided distance from the input's feature edges to the output's (both detected at
  //! feature_angle), as a fraction of the bounding-box diagonal; 0: not checked.
  double max_feature_distance = 0.0;
};

class SharedMesh : public ::testing::TestWithParam<Case> {};

TEST_P(SharedMesh, RemeshKeepsGuaranteesAndQuality) {
  const Case& c = GetParam();
  const auto path = mesh_path(c.file);
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not available";
  TriangleMesh input = read_mesh(path);
  validate_mesh(input, c.file);
  RemeshOptions options;
  options.target_vertices = c.vertices;
  options.feature_angle_deg = c.feature_angle;
  options.input_name = c.file;
  const RemeshResult result = remesh(input, options);

  ASSERT_EQ(result.mesh.num_vertices(), c.vertices);
  const Topology in = compute_topology(input);
  const Topology out = compute_topology(result.mesh);
  EXPECT_TRUE(same_topology(in, out));
  EXPECT_EQ(out.components, in.components);
  EXPECT_EQ(out.genus, in.genus);
  EXPECT_EQ(out.boundary_loops, in.boundary_loops);
  EXPECT_TRUE(out.oriented && out.edge_manifold && out.vertex_manifold);
  EXPECT_EQ(out.degenerate_faces, 0u);
  EXPECT_EQ(out.duplicate_faces, 0u);
  for (std::size_t v = 0; v < c.vertices; ++v)
    ASSERT_EQ(result.mesh.positions[v], evaluate(input, result.surface_points[v])) << "vertex " << v;

  const AngleStats angles = compute_angle_stats(result.mesh);
  EXPECT_GE(angles.avg_min_angle_deg, c.min_avg_angle);
  EXPECT_GE(angles.min_angle_deg, c.min_angle);
  EXPECT_LE(angles.share_min_below_30, c.max_share_below_30);

  // Features and boundaries: every input corner is an output vertex at exactly its position,
  // and the output boundary lies on the input boundary.
  FeatureDetection detection;
  detection.angle_deg = c.feature_angle;
  const FeatureSkeletonInfo input_features = extract_feature_skeleton(input, detection);
  std::vector<Vec3> positions = result.mesh.positions;
  auto less = [](const Vec3& a, const Vec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
  };
  std::sort(positions.begin(), positions.end(), less);
  for (Index corner : input_features.corners)
    EXPECT_TRUE(std::binary_search(positions.begin(), positions.end(), input.positions[corner], less))
        << "corner " << corner << " is lost";
  if (c.max_feature_distance > 0.0) {
    const FeatureSkeletonInfo output_features = extract_feature_skeleton(result.mesh, detection);
    Vec3 lo = input.positions[0], hi = lo;
    for (const Vec3& p : input.positions) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    EXPECT_LE(feature_edge_distance(input, input_features.edges, result.mesh, output_features.edges),
              c.max_feature_distance * norm(hi - lo));
  }
  if (in.boundary_loops > 0) {
    FeatureDetection boundary_only;
    const FeatureSkeletonInfo in_boundary = extract_feature_skeleton(input, boundary_only);
    const FeatureSkeletonInfo out_boundary = extract_feature_skeleton(result.mesh, boundary_only);
    const double diagonal = surface_distance(result.mesh, result.mesh).diagonal;
    // Each output boundary vertex (as a zero-length "edge") against the input boundary polyline.
    FeatureEdgeList boundary_vertices;
    for (const auto& e : out_boundary.edges) boundary_vertices.push_back({e[0], e[0]});
    EXPECT_FALSE(boundary_vertices.empty());
    EXPECT_LE(feature_edge_distance(result.mesh, boundary_vertices, input, in_boundary.edges),
              1e-9 * diagonal);
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, SharedMesh,
                         ::testing::Values(Case{"horse.ply", 6000, -1.0, 53.0, 0.0, 0.005},
                                           Case{"igea.off", 10000, -1.0, 53.0, 30.0, 0.0},
                                           Case{"mannequin.off", 5000, -1.0, 53.0, 30.0, 0.0},
                                           Case{"fertility.off", 5000, -1.0, 53.0, 30.0, 0.0},
                                           Case{"fandisk.obj", 4000, 40.0, 52.0, 20.0, 0.005, 1.2e-3},
                                           Case{"camelhead.off", 3800, -1.0, 52.5, 0.0, 0.01},
                                           Case{"cylinder_open.off", 1200, -1.0, 52.5, 30.0, 0.0},
                                           Case{"bones.off", 3000, -1.0, 52.0, 0.0, 0.02},
                                           Case{"couplingdown.off", 2000, 40.0, 40.0, 0.0, 0.3, 2.5e-3},
                                           Case{"openscad_logo.off", 3000, 40.0, 50.0, 0.0, 0.02, 2e-3}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           std::string name =
                               param_info.param.file.substr(0, param_info.param.file.find('.'));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace isoremesh
