// Tests of compute_topology / same_topology on procedural meshes with known answers, and on the
// shared corpus' broken files when present.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "isoremesh/metrics.h"
#include "metrics/test_shapes.h"

namespace isoremesh {
namespace {

// A 5 x 5 grid without its middle quad: one component, two boundary loops.
TriangleMesh annulus() {
  TriangleMesh g = test::grid(5);
  std::vector<Triangle> kept;
  for (std::size_t f = 0; f < g.faces.size(); ++f)
    if (f / 2 != 12) kept.push_back(g.faces[f]);
  g.faces = kept;
  return g;
}

void expect_closed_manifold(const Topology& t) {
  EXPECT_TRUE(t.edge_manifold);
  EXPECT_TRUE(t.vertex_manifold);
  EXPECT_TRUE(t.oriented);
  EXPECT_TRUE(t.orientable);
  EXPECT_EQ(t.boundary_loops, 0U);
  EXPECT_EQ(t.boundary_edges, 0U);
}

TEST(Topology, Tetrahedron) {
  const Topology t = compute_topology(test::tetrahedron());
  EXPECT_EQ(t.vertices, 4U);
  EXPECT_EQ(t.faces, 4U);
  EXPECT_EQ(t.edges, 6U);
  EXPECT_EQ(t.components, 1U);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_EQ(t.genus, 0);
  expect_closed_manifold(t);
  EXPECT_EQ(t.degenerate_faces, 0U);
  EXPECT_EQ(t.duplicate_faces, 0U);
}

TEST(Topology, Cube) {
  const Topology t = compute_topology(test::cube());
  EXPECT_EQ(t.vertices, 8U);
  EXPECT_EQ(t.faces, 12U);
  EXPECT_EQ(t.edges, 18U);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_EQ(t.genus, 0);
  expect_closed_manifold(t);
}

TEST(Topology, TorusHasGenusOne) {
  const int nu = 10, nv = 7;
  const Topology t = compute_topology(test::torus(3.0, 1.0, nu, nv));
  EXPECT_EQ(t.vertices, std::size_t(nu * nv));
  EXPECT_EQ(t.faces, std::size_t(2 * nu * nv));
  EXPECT_EQ(t.edges, std::size_t(3 * nu * nv));
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.genus, 1);
  ASSERT_EQ(t.component_genus.size(), 1U);
  EXPECT_EQ(t.component_genus[0], 1);
  expect_closed_manifold(t);
}

TEST(Topology, DiskHasOneBoundaryLoop) {
  const int n = 6;
  const Topology t = compute_topology(test::grid(n));
  EXPECT_EQ(t.components, 1U);
  EXPECT_EQ(t.boundary_loops, 1U);
  EXPECT_EQ(t.boundary_edges, std::size_t(4 * n));
  EXPECT_EQ(t.euler_characteristic, 1);
  EXPECT_EQ(t.genus, 0);
  EXPECT_TRUE(t.edge_manifold && t.vertex_manifold && t.oriented);
}

TEST(Topology, AnnulusHasTwoLoopsAndGenusZero) {
  const TriangleMesh g = annulus();
  const Topology t = compute_topology(g);
  EXPECT_EQ(t.boundary_loops, 2U);
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.genus, 0);
}

TEST(Topology, TwoDisjointComponentsKeepTheirOwnGenus) {
  const TriangleMesh m = test::disjoint_union(test::torus(3, 1, 8, 6), test::grid(3), {20, 0, 0});
  const Topology t = compute_topology(m);
  EXPECT_EQ(t.components, 2U);
  ASSERT_EQ(t.component_genus.size(), 2U);
  EXPECT_EQ(t.component_genus[0], 1);
  EXPECT_EQ(t.component_genus[1], 0);
  EXPECT_EQ(t.component_boundary_loops[0], 0U);
  EXPECT_EQ(t.component_boundary_loops[1], 1U);
  EXPECT_EQ(t.component_faces[0], 96U);
  EXPECT_EQ(t.component_faces[1], 18U);
  EXPECT_EQ(t.genus, 1);
  EXPECT_EQ(t.boundary_loops, 1U);
  EXPECT_EQ(t.euler_characteristic, 0 + 1);
}

TEST(Topology, NonManifoldEdgeIsDetected) {
  TriangleMesh m = test::tetrahedron();
  m.positions.push_back({0.5, -1, 0.5});
  m.faces.push_back({0, 1, 4});  // a fin on edge 0-1: three faces
  const Topology t = compute_topology(m);
  EXPECT_FALSE(t.edge_manifold);
  EXPECT_EQ(t.non_manifold_edges, 1U);
  EXPECT_EQ(t.genus, -1);
  EXPECT_EQ(t.components, 1U);
}

TEST(Topology, NonManifoldVertexIsDetected) {
  // Two tetrahedra sharing one vertex: edge-manifold, but vertex 0 has two fans.
  TriangleMesh m = test::tetrahedron();
  m.positions.insert(m.positions.end(), {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}});
  m.faces.insert(m.faces.end(), {{0, 5, 4}, {0, 4, 6}, {4, 5, 6}, {5, 0, 6}});
  const Topology t = compute_topology(m);
  EXPECT_TRUE(t.edge_manifold);
  EXPECT_FALSE(t.vertex_manifold);
  EXPECT_EQ(t.non_manifold_vertices, 1U);
  EXPECT_EQ(t.components, 1U);
  EXPECT_EQ(t.genus, -1);
}

TEST(Topology, OrientationAndOrientability) {
  TriangleMesh m = test::cube();
  std::swap(m.faces[3][1], m.faces[3][2]);  // one flipped face: three edges disagree
  Topology t = compute_topology(m);
  EXPECT_FALSE(t.oriented);
  EXPECT_TRUE(t.orientable);
  EXPECT_EQ(t.inconsistent_edges, 3U);
  EXPECT_EQ(t.genus, 0);  // orientable, so the genus is still defined

  // Moebius strip: a 1 x n strip glued with a half twist.
  TriangleMesh s;
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    const double u = 2 * std::numbers::pi * i / n;
    for (const double w : {-0.3, 0.3})
      s.positions.push_back({(1 + w * std::cos(u / 2)) * std::cos(u), (1 + w * std::cos(u / 2)) * std::sin(u),
                             w * std::sin(u / 2)});
  }
  for (int i = 0; i < n; ++i) {
    const Index a = Index(2 * i), b = Index(2 * i + 1);
    Index c = Index(2 * ((i + 1) % n)), d = Index(2 * ((i + 1) % n) + 1);
    if (i == n - 1) std::swap(c, d);  // the twist
    s.faces.push_back({a, c, d});
    s.faces.push_back({a, d, b});
  }
  t = compute_topology(s);
  EXPECT_FALSE(t.orientable);
  EXPECT_FALSE(t.oriented);
  EXPECT_EQ(t.boundary_loops, 1U);  // the Moebius strip has a single boundary curve
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.genus, -1);
}

TEST(Topology, DegenerateDuplicateInvalidAndUnreferenced) {
  TriangleMesh m = test::tetrahedron();
  m.positions.push_back({9, 9, 9});    // 4: unreferenced
  m.positions.push_back({0.5, 0, 0});  // 5: on edge 0-1
  m.faces.push_back({0, 2, 1});        // duplicate (same orientation)
  m.faces.push_back({1, 2, 0});        // duplicate (flipped)
  m.faces.push_back({0, 1, 5});        // zero area
  m.faces.push_back({2, 2, 3});        // repeated index
  m.faces.push_back({0, 1, 42});       // invalid
  Topology t;
  ASSERT_NO_THROW(t = compute_topology(m));
  EXPECT_EQ(t.faces, 9U);
  EXPECT_EQ(t.invalid_faces, 1U);
  EXPECT_EQ(t.repeated_index_faces, 1U);
  EXPECT_EQ(t.degenerate_faces, 2U);
  EXPECT_EQ(t.duplicate_faces, 2U);
  EXPECT_EQ(t.unreferenced_vertices, 1U);
  EXPECT_EQ(t.referenced_vertices, 5U);
  EXPECT_FALSE(t.edge_manifold);  // edge 0-1 now has four faces
  EXPECT_EQ(t.genus, -1);
}

TEST(Topology, EmptyAndIndexOnlyMeshesDoNotThrow) {
  const Topology e = compute_topology(TriangleMesh{});
  EXPECT_EQ(e.components, 0U);
  EXPECT_EQ(e.genus, 0);
  TriangleMesh only_bad;
  only_bad.faces = {{0, 1, 2}, {Index(-1), 0, 5}};
  const Topology b = compute_topology(only_bad);
  EXPECT_EQ(b.invalid_faces, 2U);
  EXPECT_EQ(b.components, 0U);
}

TEST(Topology, SameTopology) {
  const Topology sphere_a = compute_topology(test::icosphere(1, 1));
  const Topology sphere_b = compute_topology(test::cube());
  const Topology torus = compute_topology(test::torus(3, 1, 9, 5));
  const Topology disk = compute_topology(test::grid(4));
  EXPECT_TRUE(same_topology(sphere_a, sphere_b));
  EXPECT_FALSE(same_topology(sphere_a, torus));
  EXPECT_FALSE(same_topology(sphere_a, disk));
  // Components may be listed in any order.
  const TriangleMesh a =
      test::disjoint_union(test::disjoint_union(test::torus(3, 1, 8, 5), test::cube(), {10, 0, 0}),
                           test::tetrahedron(), {20, 0, 0});
  const TriangleMesh b =
      test::disjoint_union(test::disjoint_union(test::cube(), test::tetrahedron(), {10, 0, 0}),
                           test::torus(3, 1, 6, 6), {20, 0, 0});
  EXPECT_TRUE(same_topology(compute_topology(a), compute_topology(b)));
  // Equal totals (2 components, chi 2, 2 boundary loops) but different surfaces:
  // two disks versus an annulus and a sphere.
  const TriangleMesh two_disks = test::disjoint_union(test::grid(3), test::grid(3), {10, 0, 0});
  const TriangleMesh annulus_sphere = test::disjoint_union(annulus(), test::cube(), {10, 0, 0});
  const Topology ta = compute_topology(two_disks);
  const Topology tb = compute_topology(annulus_sphere);
  ASSERT_EQ(ta.euler_characteristic, tb.euler_characteristic);
  ASSERT_EQ(ta.boundary_loops, tb.boundary_loops);
  ASSERT_EQ(ta.components, tb.components);
  EXPECT_FALSE(same_topology(ta, tb));
}

// Reads the plain OFF files of the shared corpus ("3 a b c" faces, '#' comments); the io library
// is a separate stage, and these files are simple enough.
TriangleMesh read_simple_off(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line, magic;
  std::vector<std::string> tokens;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find('#'));
    std::istringstream ls(line);
    for (std::string tok; ls >> tok;) tokens.push_back(tok);
  }
  TriangleMesh m;
  std::size_t k = 1;  // after "OFF"
  const auto nv = std::stoul(tokens.at(k++));
  const auto nf = std::stoul(tokens.at(k++));
  ++k;
  for (std::size_t v = 0; v < nv; ++v, k += 3)
    m.positions.push_back(
        {std::stod(tokens.at(k)), std::stod(tokens.at(k + 1)), std::stod(tokens.at(k + 2))});
  for (std::size_t f = 0; f < nf; ++f, k += 4)
    m.faces.push_back({Index(std::stol(tokens.at(k + 1))), Index(std::stol(tokens.at(k + 2))),
                       Index(std::stol(tokens.at(k + 3)))});
  return m;
}

struct CorpusCase {
  const char* file;
  std::size_t components, boundary_loops;
  long genus;  // -1 = undefined
  bool edge_manifold;
  std::size_t non_manifold_vertices;
};

TEST(Topology, SharedCorpusAgreesWithManifest) {
  const std::filesystem::path dir = std::filesystem::path(ISOREMESH_SHARED_DIR) / "meshes";
  if (!std::filesystem::exists(dir / "bad" / "nonmanifold_edge.off"))
    GTEST_SKIP() << "shared meshes not found";
  // Values from meshes/MANIFEST.md.
  const CorpusCase cases[] = {
      {"fertility.off", 1, 0, 4, true, 0},
      {"cylinder_open.off", 1, 2, 0, true, 0},
      {"bones.off", 26, 0, 0, true, 0},
      {"couplingdown.off", 1, 0, 9, true, 0},
      {"bad/nonmanifold_edge.off", 1, 1, -1, false, 0},
      {"bad/nonmanifold_vertex.off", 1, 0, -1, true, 1},
      {"bad/moebius.off", 1, 1, -1, true, 0},
      {"bad/inconsistent_orientation.off", 1, 0, 0, true, 0},
      {"bad/degenerate_faces.off", 1, 1, -1, true, 2},
      {"bad/duplicated_vertices_soup.off", 8, 8, 0, true, 0},
      {"bad/isolated_vertices.off", 1, 0, 0, true, 0},
  };
  for (const CorpusCase& c : cases) {
    SCOPED_TRACE(c.file);
    if (!std::filesystem::exists(dir / c.file)) continue;
    const Topology t = compute_topology(read_simple_off(dir / c.file));
    EXPECT_EQ(t.components, c.components);
    EXPECT_EQ(t.boundary_loops, c.boundary_loops);
    EXPECT_EQ(t.genus, c.genus);
    EXPECT_EQ(t.edge_manifold, c.edge_manifold);
    EXPECT_EQ(t.non_manifold_vertices, c.non_manifold_vertices);
  }
  const Topology moebius = compute_topology(read_simple_off(dir / "bad/moebius.off"));
  EXPECT_FALSE(moebius.orientable);
  const Topology shuffled = compute_topology(read_simple_off(dir / "bad/inconsistent_orientation.off"));
  EXPECT_EQ(shuffled.inconsistent_edges, 9U);
  EXPECT_TRUE(shuffled.orientable);
  const Topology degenerate = compute_topology(read_simple_off(dir / "bad/degenerate_faces.off"));
  EXPECT_EQ(degenerate.degenerate_faces, 2U);
  EXPECT_EQ(degenerate.repeated_index_faces, 1U);
  const Topology isolated = compute_topology(read_simple_off(dir / "bad/isolated_vertices.off"));
  EXPECT_EQ(isolated.unreferenced_vertices, 3U);
}

TEST(Topology, LargeTorus) {
  const TriangleMesh t = test::torus(3.0, 1.0, 500, 400);  // 400k faces
  const Topology topo = compute_topology(t);
  EXPECT_EQ(topo.genus, 1);
  EXPECT_EQ(topo.faces, 400000u);
  EXPECT_EQ(topo.boundary_loops, 0u);
}

TEST(Topology, DuplicatesAroundAVertexOfHighValence) {
  // A fan of 40 faces around vertex 0 (its group of faces is sorted apart from the others'),
  // three of them repeated, one of those twice and flipped: 4 duplicates in all.
  TriangleMesh m;
  m.positions.push_back({0, 0, 0});
  constexpr int kSides = 40;
  for (int k = 0; k < kSides; ++k) {
    const double a = 2.0 * 3.141592653589793 * k / kSides;
    m.positions.push_back({std::cos(a), std::sin(a), 0});
  }
  for (Index k = 0; k < kSides; ++k) m.faces.push_back({0, 1 + k, 1 + (k + 1) % kSides});
  m.faces.push_back({0, 5, 6});
  m.faces.push_back({6, 5, 0});
  m.faces.push_back({1 + 20, 1 + 21, 0});
  m.faces.push_back({0, 1 + 39, 1});
  const Topology t = compute_topology(m);
  EXPECT_EQ(t.duplicate_faces, 4U);
  m.faces.resize(kSides);
  EXPECT_EQ(compute_topology(m).duplicate_faces, 0U);
}

}  // namespace
}  // namespace isoremesh
