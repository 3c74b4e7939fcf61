// Mesh slicing (ALGORITHM.md §11): the sliced mesh is the same surface (every face inside an input
// face, covering it), with the same topology, new vertices only on original edges, no degenerate
// faces, short sub-edges along the cut edges, features carried to sub-edges and the density
// interpolated.
#include "preprocess/slicing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "isoremesh/shapes.h"
#include "preprocess/density.h"
#include "preprocess/features.h"
#include "preprocess/preprocess.h"
#include "support/mesh_checks.h"

namespace isoremesh {
namespace {

struct Case {
  const char* name;
  TriangleMesh mesh;
};

std::vector<Case> cases() {
  return {{"skinny_plane", shapes::skinny_plane(40)},
          {"capped_cylinder", shapes::capped_cylinder(1.0, 6.0, 40, 1, 1)},
          {"cube", shapes::cube(1)},
          {"icosphere", shapes::icosphere(2)},
          {"plane_with_hole", shapes::plane_with_hole(1.0, 0.25, 24)}};
}

double total_area(const ReferenceMesh& r) {
  double a = 0.0;
  for (double x : r.face_areas) a += x;
  return a;
}

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp(dot(p - a, d) / squared_norm(d), 0.0, 1.0);
  return distance(p, a + d * t);
}

ReferenceMesh sliced(const ReferenceMesh& r, double relative_spacing, SliceStats* stats = nullptr) {
  SliceOptions options;
  options.spacing = relative_spacing * r.bbox_diagonal;
  return slice_mesh(r, options, stats);
}

TEST(Slicing, SameSurfaceEveryFaceInsideItsInputFace) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    const ReferenceMesh r = ReferenceMesh::build(c.mesh);
    SliceStats stats;
    const ReferenceMesh s = sliced(r, 0.05, &stats);
    ASSERT_GT(s.num_faces(), r.num_faces());
    EXPECT_EQ(stats.faces_before, r.faces.size());
    EXPECT_EQ(stats.faces_after, s.faces.size());
    EXPECT_EQ(stats.vertices_after, s.positions.size());
    ASSERT_EQ(s.input_corner_bary.size(), s.faces.size());
    const double tol = 1e-12 * r.bbox_diagonal;
    EXPECT_EQ(s.bbox_diagonal, r.bbox_diagonal);

    // Each corner of a sliced face, evaluated in its input face with non-negative coordinates that
    // sum to 1, is the corner's position: the face lies inside its input face (one direction of
    // the Hausdorff distance). Per input face the areas add up and the normals agree, so the
    // sliced faces cover it without overlap (the other direction).
    std::vector<double> area_of_input(r.faces.size(), 0.0);
    for (Index f = 0; f < s.num_faces(); ++f) {
      const Index g = s.input_face[f];
      for (int i = 0; i < 3; ++i) {
        const auto& b = s.input_corner_bary[f][static_cast<std::size_t>(i)];
        EXPECT_GE(std::min({b[0], b[1], b[2]}), 0.0);
        EXPECT_NEAR(b[0] + b[1] + b[2], 1.0, 1e-15);
        const SurfacePoint p{g, b};
        EXPECT_LE(distance(r.point(p), s.corner(f, i)), tol);
      }
      EXPECT_GT(dot(s.face_normals[f], r.face_normals[g]), 0.999999);
      area_of_input[g] += s.face_areas[f];
    }
    for (Index g = 0; g < r.num_faces(); ++g)
      EXPECT_NEAR(area_of_input[g], r.face_areas[g], 1e-12 * r.face_areas[g]);
    EXPECT_NEAR(total_area(s), total_area(r), 1e-12 * total_area(r));
  }
}

TEST(Slicing, TopologyAndVertices) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    const ReferenceMesh r = ReferenceMesh::build(c.mesh);
    const ReferenceMesh s = sliced(r, 0.05);
    const auto before = testing::soup_topology(r.faces, r.positions.size());
    const auto after = testing::soup_topology(s.faces, s.positions.size());
    EXPECT_TRUE(testing::same_soup_topology(before, after));
    EXPECT_EQ(before.euler, after.euler);
    EXPECT_TRUE(after.manifold_oriented);

    // Original vertices keep their index and position bit for bit.
    for (Index v = 0; v < r.num_vertices(); ++v) {
      EXPECT_EQ(s.positions[v], r.positions[v]);
      EXPECT_EQ(s.input_vertex[v], r.input_vertex[v]);
    }
    // New vertices lie on an original edge: in every sliced face, a new corner has exactly one
    // zero coordinate in its input face, and lies on that edge to round-off.
    const double tol = 1e-12 * r.bbox_diagonal;
    std::size_t checked = 0;
    for (Index f = 0; f < s.num_faces(); ++f)
      for (int i = 0; i < 3; ++i) {
        const Index v = s.faces[f][static_cast<std::size_t>(i)];
        if (v < r.num_vertices()) continue;
        EXPECT_EQ(s.input_vertex[v], kInvalidIndex);
        const auto& b = s.input_corner_bary[f][static_cast<std::size_t>(i)];
        int zeros = 0, zero = 0;
        for (int m = 0; m < 3; ++m)
          if (b[static_cast<std::size_t>(m)] == 0.0) ++zeros, zero = m;
        ASSERT_EQ(zeros, 1);
        const Index g = s.input_face[f];
        EXPECT_LE(
            point_segment_distance(s.positions[v], r.corner(g, (zero + 1) % 3), r.corner(g, (zero + 2) % 3)),
            tol);
        ++checked;
      }
    EXPECT_GT(checked, 0u);
  }
}

TEST(Slicing, PositiveAreasAndShortSubEdgesAlongCutEdges) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    const ReferenceMesh r = ReferenceMesh::build(c.mesh);
    SliceStats stats;
    const ReferenceMesh s = sliced(r, 0.02, &stats);
    for (Index f = 0; f < s.num_faces(); ++f) EXPECT_GT(s.face_areas[f], 0.0) << "face " << f;
    // A sub-edge on an original edge runs between consecutive plane crossings (or an end), so it
    // stays inside one grid cell: at most g·√3 (plus the merge tolerance).
    const double bound = stats.spacing * std::sqrt(3.0) + 4e-6 * r.bbox_diagonal;
    double longest_original = 0.0;
    for (Index f = 0; f < r.num_faces(); ++f)
      for (int i = 0; i < 3; ++i)
        longest_original = std::max(longest_original, distance(r.corner(f, i), r.corner(f, (i + 1) % 3)));
    ASSERT_GT(longest_original, bound);  // the case does need slicing
    for (Index f = 0; f < s.num_faces(); ++f) {
      const Index g = s.input_face[f];
      for (int i = 0; i < 3; ++i) {
        const auto& b0 = s.input_corner_bary[f][static_cast<std::size_t>(i)];
        const auto& b1 = s.input_corner_bary[f][static_cast<std::size_t>((i + 1) % 3)];
        // On an original edge: both ends share a zero coordinate in the input face.
        bool on_edge = false;
        for (std::size_t m = 0; m < 3; ++m) on_edge = on_edge || (b0[m] == 0.0 && b1[m] == 0.0);
        if (on_edge) {
          EXPECT_LE(distance(s.corner(f, i), s.corner(f, (i + 1) % 3)), bound) << "input face " << g;
        }
      }
    }
  }
}

TEST(Slicing, NeedlesBecomeShortEdges) {
  // The side of a one-ring cylinder is all needles (height 6, width ≈ 0.16): sliced, every
  // edge is shorter than the grid cell diagonal.
  const ReferenceMesh r = ReferenceMesh::build(shapes::open_cylinder(1.0, 6.0, 40, 1));
  SliceStats stats;
  const ReferenceMesh s = sliced(r, 0.05, &stats);
  const double bound = stats.spacing * std::sqrt(3.0);
  double longest_before = 0.0, longest_after = 0.0;
  for (Index f = 0; f < r.num_faces(); ++f)
    for (int i = 0; i < 3; ++i)
      longest_before = std::max(longest_before, distance(r.corner(f, i), r.corner(f, (i + 1) % 3)));
  for (Index f = 0; f < s.num_faces(); ++f)
    for (int i = 0; i < 3; ++i)
      longest_after = std::max(longest_after, distance(s.corner(f, i), s.corner(f, (i + 1) % 3)));
  EXPECT_GT(longest_before, 10.0 * bound);
  EXPECT_LE(longest_after, bound);
}

TEST(Slicing, SharedEdgesGetTheSameVertices) {
  // Both faces of a cut edge use the same new vertices, so R is watertight: ReferenceMesh::build
  // pairs every interior edge (no new boundary).
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    const ReferenceMesh r = ReferenceMesh::build(c.mesh);
    const ReferenceMesh s = sliced(r, 0.03);
    std::size_t boundary_before = 0, boundary_after = 0;
    double length_before = 0.0, length_after = 0.0;
    for (Index fe = 0; fe < r.across.size(); ++fe)
      if (r.is_boundary_edge(fe))
        ++boundary_before, length_before += distance(r.corner(face_of(fe), edge_of(fe)),
                                                     r.corner(face_of(fe), (edge_of(fe) + 1) % 3));
    for (Index fe = 0; fe < s.across.size(); ++fe)
      if (s.is_boundary_edge(fe))
        ++boundary_after, length_after += distance(s.corner(face_of(fe), edge_of(fe)),
                                                   s.corner(face_of(fe), (edge_of(fe) + 1) % 3));
    EXPECT_GE(boundary_after, boundary_before);
    EXPECT_NEAR(length_after, length_before, 1e-12 * r.bbox_diagonal * static_cast<double>(boundary_after));
  }
}

TEST(Slicing, FeatureEdgesCarryToSubEdges) {
  ReferenceMesh r = ReferenceMesh::build(shapes::cube(2));
  FeatureOptions features;
  features.angle_deg = 40.0;
  tag_feature_edges(r, features);
  const ReferenceMesh s = sliced(r, 0.04);
  // Feature flags: a sub-edge is a feature exactly when it lies on a feature edge of the input.
  double length_before = 0.0, length_after = 0.0;
  for (Index fe = 0; fe < r.feature.size(); ++fe)
    if (r.is_feature_edge(fe))
      length_before +=
          distance(r.corner(face_of(fe), edge_of(fe)), r.corner(face_of(fe), (edge_of(fe) + 1) % 3));
  std::size_t feature_sub_edges = 0;
  for (Index f = 0; f < s.num_faces(); ++f)
    for (int i = 0; i < 3; ++i) {
      const Index fe = face_edge(f, i);
      const Vec3 a = s.corner(f, i), b = s.corner(f, (i + 1) % 3);
      // On the cube [-1,1]³, a crease sub-edge keeps the same two coordinates at ±1 (exactly: the
      // cut points interpolate between equal values).
      bool crease = false;
      for (int m1 = 0; m1 < 3; ++m1)
        for (int m2 = m1 + 1; m2 < 3; ++m2)
          crease = crease ||
                   (std::abs(a[m1]) == 1.0 && std::abs(a[m2]) == 1.0 && a[m1] == b[m1] && a[m2] == b[m2]);
      EXPECT_EQ(s.is_feature_edge(fe), crease)
          << a.x << " " << a.y << " " << a.z << " -> " << b.x << " " << b.y << " " << b.z;
      EXPECT_EQ(s.is_feature_edge(fe), s.across[fe] != kInvalidIndex && s.is_feature_edge(s.across[fe]));
      if (s.is_feature_edge(fe)) {
        ++feature_sub_edges;
        length_after += distance(a, b);
      }
    }
  EXPECT_NEAR(length_after, length_before, 1e-12 * length_before);
  EXPECT_GT(feature_sub_edges, 2 * 12 * 2u);
  // The skeleton of the sliced mesh has the same corners and backbones.
  const FeatureSkeleton before = build_skeleton(r, 45.0);
  const FeatureSkeleton after = build_skeleton(s, 45.0);
  EXPECT_EQ(after.corners, before.corners);  // the 8 cube corners keep their vertex ids
  EXPECT_EQ(after.backbones.size(), before.backbones.size());
}

TEST(Slicing, UserFeatureEdgesAndDensityThroughPreprocess) {
  // A user feature edge across the skinny plane, and a user density linear in x: after slicing,
  // the edge's sub-edges are features and every vertex has the density 1 + 3x (linear
  // interpolation along the cut edges is exact for a linear field).
  const TriangleMesh mesh = shapes::skinny_plane(24);
  const ReferenceMesh plain = ReferenceMesh::build(mesh);
  // The longest interior edge of the input as the user edge.
  std::array<Index, 2> user{};
  double longest = 0.0;
  for (Index fe = 0; fe < plain.across.size(); ++fe) {
    if (plain.is_boundary_edge(fe)) continue;
    const Index f = face_of(fe);
    const int i = edge_of(fe);
    const double l = distance(plain.corner(f, i), plain.corner(f, (i + 1) % 3));
    if (l > longest) {
      longest = l;
      user = {plain.faces[f][static_cast<std::size_t>(i)],
              plain.faces[f][static_cast<std::size_t>((i + 1) % 3)]};
    }
  }
  PreprocessOptions options;
  options.reorder = false;
  options.features.user_edges = {user};
  options.density.mode = DensityMode::user;
  for (const Vec3& p : mesh.positions) options.density.values.push_back(1.0 + 3.0 * p.x);
  options.slice.spacing = 0.05 * plain.bbox_diagonal;
  SliceStats stats;
  const ReferenceMesh s = preprocess(mesh, options, "skinny", &stats);
  ASSERT_GT(stats.vertices_after, stats.vertices_before);
  ASSERT_EQ(s.vertex_normals.size(), s.positions.size());
  for (Index v = 0; v < s.num_vertices(); ++v) EXPECT_NEAR(s.density[v], 1.0 + 3.0 * s.positions[v].x, 1e-12);

  const Vec3 a = mesh.positions[user[0]], b = mesh.positions[user[1]];
  double user_length = 0.0;
  std::size_t user_sub_edges = 0;
  for (Index fe = 0; fe < s.feature.size(); ++fe) {
    if (!s.is_feature_edge(fe) || s.is_boundary_edge(fe)) continue;
    const Vec3 p = s.corner(face_of(fe), edge_of(fe)), q = s.corner(face_of(fe), (edge_of(fe) + 1) % 3);
    EXPECT_LE(point_segment_distance(p, a, b), 1e-12);
    EXPECT_LE(point_segment_distance(q, a, b), 1e-12);
    user_length += distance(p, q);
    ++user_sub_edges;
  }
  EXPECT_NEAR(user_length, 2.0 * distance(a, b), 1e-12);  // both half-edges
  EXPECT_GT(user_sub_edges, 2u * 5u);
}

TEST(Slicing, MapsSurfacePointsBackToInputFaces) {
  const TriangleMesh mesh = shapes::capped_cylinder(1.0, 6.0, 40, 1, 1);
  PreprocessOptions options;
  options.slice.spacing = 0.04 * ReferenceMesh::build(mesh).bbox_diagonal;
  const ReferenceMesh s = preprocess(mesh, options);  // reordered: the maps must follow
  for (Index f = 0; f < s.num_faces(); f += 7) {
    const SurfacePoint p{f, {0.2, 0.3, 0.5}};
    const SurfacePoint q = s.to_input(p);
    EXPECT_LE(distance(s.point(p), evaluate(mesh, q)), 1e-12 * s.bbox_diagonal);
  }
  // Original vertices map to exact unit coordinates at their input corner.
  for (Index v = 0; v < s.num_vertices(); ++v) {
    if (s.input_vertex[v] == kInvalidIndex) continue;
    const SurfacePoint q = s.to_input(s.vertex_point(v));
    EXPECT_EQ(evaluate(mesh, q), mesh.positions[s.input_vertex[v]]);
  }
}

TEST(Slicing, DeterministicAndOffWhenSpacingIsZero) {
  const ReferenceMesh r = ReferenceMesh::build(shapes::capped_cylinder(1.0, 6.0, 40, 1, 1));
  const ReferenceMesh a = sliced(r, 0.05), b = sliced(r, 0.05);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.faces, b.faces);
  const ReferenceMesh off = slice_mesh(r, SliceOptions{});
  EXPECT_EQ(off.faces, r.faces);
  EXPECT_TRUE(off.input_corner_bary.empty());
}

TEST(Slicing, SpacingForBudget) {
  // 2n equilateral triangles of side h cover 2n·(√3/4)h².
  const double h = slice_spacing_for_budget(2.0 * 1000 * std::sqrt(3.0) / 4.0 * 0.01, 1000, 1.0);
  EXPECT_NEAR(h, 0.1, 1e-12);
  EXPECT_NEAR(slice_spacing_for_budget(1.0, 100, 2.0), 2.0 * slice_spacing_for_budget(1.0, 100, 1.0), 1e-15);
  EXPECT_EQ(slice_spacing_for_budget(0.0, 100, 1.0), 0.0);
}

}  // namespace
}  // namespace isoremesh
