#include "mesh/halfedge_mesh.h"

#include <gtest/gtest.h>

#include <set>

#include "isoremesh/errors.h"
#include "mesh/rng.h"

namespace isoremesh {
namespace {

std::vector<Triangle> octahedron() {
  // vertices: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z; CCW seen from outside
  return {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
}

// An n x n grid of vertices in the plane (an open disk).
std::vector<Triangle> grid(Index n) {
  std::vector<Triangle> faces;
  for (Index j = 0; j + 1 < n; ++j)
    for (Index i = 0; i + 1 < n; ++i) {
      const Index a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  return faces;
}

long euler(const HalfedgeMesh& m) {
  long e = 0;
  for (Index h = 0; h < m.halfedges_size(); h += 2) e += m.is_deleted_halfedge(h) ? 0 : 1;
  return static_cast<long>(m.num_vertices()) - e + static_cast<long>(m.num_faces());
}

TEST(HalfedgeMesh, BuildsClosedAndOpenMeshes) {
  HalfedgeMesh closed(6, octahedron());
  EXPECT_EQ(closed.check(), "");
  EXPECT_EQ(euler(closed), 2);
  for (Index v = 0; v < 6; ++v) {
    EXPECT_EQ(closed.valence(v), 4u);
    EXPECT_FALSE(closed.is_boundary_vertex(v));
  }
  HalfedgeMesh open(16, grid(4));
  EXPECT_EQ(open.check(), "");
  EXPECT_EQ(euler(open), 1);
  EXPECT_TRUE(open.is_boundary_vertex(0));
  EXPECT_FALSE(open.is_boundary_vertex(5));
  EXPECT_NE(open.find_halfedge(0, 1), HalfedgeMesh::kInvalid);
  EXPECT_EQ(open.find_halfedge(0, 15), HalfedgeMesh::kInvalid);
}

TEST(HalfedgeMesh, BuildsAHighValenceFan) {
  // A closed fan of 100 triangles around vertex 0, capped by a second fan around vertex 101:
  // vertex 0 has more edges than the construction sorts by insertion.
  constexpr Index n = 100;
  std::vector<Triangle> faces;
  for (Index i = 0; i < n; ++i) {
    const Index a = 1 + i, b = 1 + (i + 1) % n;
    faces.push_back({0, a, b});
    faces.push_back({n + 1, b, a});
  }
  const HalfedgeMesh m(n + 2, faces);
  EXPECT_EQ(m.check(), "");
  EXPECT_EQ(euler(m), 2);
  EXPECT_EQ(m.valence(0), n);
  EXPECT_EQ(m.valence(n + 1), n);
  for (Index i = 1; i <= n; ++i) {
    EXPECT_EQ(m.valence(i), 4u);
    const Index h = m.find_halfedge(0, i);
    ASSERT_NE(h, HalfedgeMesh::kInvalid);
    EXPECT_EQ(m.to_vertex(h), i);
    EXPECT_EQ(m.from_vertex(HalfedgeMesh::opposite(h)), i);
  }
  EXPECT_THROW(HalfedgeMesh(3, {{0, 1, 3}}), InvalidInput);  // out-of-range index
  EXPECT_THROW(HalfedgeMesh(3, {{0, 1, 1}}), InvalidInput);  // repeated index
}

TEST(HalfedgeMesh, RejectsNonManifoldAndMisoriented) {
  EXPECT_THROW(HalfedgeMesh(5, {{0, 1, 2}, {0, 1, 3}, {1, 0, 4}}), InvalidInput);  // three faces on (0,1)
  EXPECT_THROW(HalfedgeMesh(4, {{0, 1, 2}, {0, 1, 3}}), InvalidInput);             // same direction twice
  // bow tie: two triangles sharing only vertex 0
  EXPECT_THROW(HalfedgeMesh(5, {{0, 1, 2}, {0, 3, 4}}), InvalidInput);
}

TEST(HalfedgeMesh, LinkOrderMatchesFaces) {
  HalfedgeMesh m(16, grid(4));
  for (Index v : {Index{5}, Index{0}, Index{1}, Index{15}}) {
    const auto ring = m.link(v);
    const std::size_t faces = m.is_boundary_vertex(v) ? ring.size() - 1 : ring.size();
    std::set<std::array<Index, 3>> expected;
    for (const auto& t : m.triangles())
      for (int i = 0; i < 3; ++i)
        if (t[static_cast<std::size_t>(i)] == v)
          expected.insert(
              {v, t[static_cast<std::size_t>((i + 1) % 3)], t[static_cast<std::size_t>((i + 2) % 3)]});
    ASSERT_EQ(expected.size(), faces) << "vertex " << v;
    for (std::size_t i = 0; i < faces; ++i)
      EXPECT_TRUE(expected.count({v, ring[i], ring[(i + 1) % ring.size()]})) << "vertex " << v << " i " << i;
  }
}

TEST(HalfedgeMesh, RandomFlipsKeepInvariants) {
  HalfedgeMesh m(16, grid(4));
  Rng rng(7);
  int flips = 0;
  for (int k = 0; k < 500; ++k) {
    const Index h = static_cast<Index>(rng.below(m.halfedges_size()));
    if (!m.is_flip_ok(h)) continue;
    const Index c = m.to_vertex(m.next(h));
    const Index d = m.to_vertex(m.next(HalfedgeMesh::opposite(h)));
    m.flip(h);
    ++flips;
    EXPECT_EQ(m.from_vertex(h), c);
    EXPECT_EQ(m.to_vertex(h), d);
    ASSERT_EQ(m.check(), "") << "after flip " << k;
  }
  EXPECT_GT(flips, 50);
  EXPECT_EQ(euler(m), 1);
}

// is_flip_ok stops its valence counts and its search for the edge c–d early; it must still
// answer as the definition does, on open and closed meshes, after flips have made vertices of
// valence 3 and joined opposite vertices, and around a vertex of high valence.
TEST(HalfedgeMesh, FlipTestAgreesWithItsDefinition) {
  auto by_definition = [](const HalfedgeMesh& m, Index h) {
    if (m.is_boundary_edge(h)) return false;
    const Index a = m.from_vertex(h), b = m.to_vertex(h);
    const Index c = m.to_vertex(m.next(h)), d = m.to_vertex(m.next(HalfedgeMesh::opposite(h)));
    const auto keeps = [&](Index v) { return m.valence(v) >= (m.is_boundary_vertex(v) ? 3U : 4U); };
    return c != d && keeps(a) && keeps(b) && m.find_halfedge(c, d) == HalfedgeMesh::kInvalid;
  };
  // A fan of 40 triangles around vertex 0, closed into a cone by a second fan around vertex 41.
  std::vector<Triangle> cone;
  for (Index k = 0; k < 40; ++k) {
    const Index u = 1 + k, w = 1 + (k + 1) % 40;
    cone.push_back({0, u, w});
    cone.push_back({41, w, u});
  }
  std::vector<HalfedgeMesh> meshes;
  meshes.emplace_back(16, grid(4));
  meshes.emplace_back(6, octahedron());
  meshes.emplace_back(42, cone);
  int agreed_true = 0, agreed_false = 0;
  Rng rng(11);
  for (HalfedgeMesh& m : meshes)
    for (int round = 0; round < 60; ++round) {
      for (Index h = 0; h < m.halfedges_size(); ++h) {
        const bool expected = by_definition(m, h);
        ASSERT_EQ(m.is_flip_ok(h), expected) << "half-edge " << h << " round " << round;
        (expected ? agreed_true : agreed_false) += 1;
      }
      const Index h = static_cast<Index>(rng.below(m.halfedges_size()));
      if (m.is_flip_ok(h)) m.flip(h);
    }
  EXPECT_GT(agreed_true, 1000);
  EXPECT_GT(agreed_false, 1000);
}

TEST(HalfedgeMesh, SplitsFacesAndEdges) {
  HalfedgeMesh m(16, grid(4));
  const Index v = m.add_vertex();
  m.split_face(0, v);
  ASSERT_EQ(m.check(), "");
  EXPECT_EQ(m.valence(v), 3u);
  const Index boundary_h = m.find_halfedge(1, 0);  // (0,1) lies on the boundary
  ASSERT_NE(boundary_h, HalfedgeMesh::kInvalid);
  const Index interior = m.find_halfedge(5, 10);
  ASSERT_NE(interior, HalfedgeMesh::kInvalid);
  m.set_feature_edge(interior, true);
  const Index w = m.add_vertex();
  m.split_edge(interior, w);
  ASSERT_EQ(m.check(), "");
  EXPECT_EQ(m.to_vertex(interior), w);
  EXPECT_EQ(m.valence(w), 4u);
  EXPECT_EQ(m.feature_valence(w), 2);
  const Index u = m.add_vertex();
  m.split_edge(m.is_boundary_halfedge(boundary_h) ? boundary_h : HalfedgeMesh::opposite(boundary_h), u);
  ASSERT_EQ(m.check(), "");
  EXPECT_TRUE(m.is_boundary_vertex(u));
  EXPECT_EQ(m.valence(u), 3u);
  EXPECT_EQ(euler(m), 1);
}

TEST(HalfedgeMesh, ReplaceStarInteriorAndBoundary) {
  HalfedgeMesh m(16, grid(4));
  // interior vertex 5: fan triangulation of its link from w_0
  auto ring = m.link(5);
  std::vector<Triangle> fan;
  for (std::size_t i = 1; i + 1 < ring.size(); ++i) fan.push_back({ring[0], ring[i], ring[i + 1]});
  ASSERT_TRUE(m.replace_star(5, fan));
  ASSERT_EQ(m.check(), "");
  EXPECT_TRUE(m.is_deleted_vertex(5));
  EXPECT_EQ(euler(m), 1);
  // boundary vertex 1 (neighbours on the bottom row)
  ring = m.link(1);
  ASSERT_GE(ring.size(), 3u);
  fan.clear();
  for (std::size_t i = 1; i + 1 < ring.size(); ++i) fan.push_back({ring[0], ring[i], ring[i + 1]});
  const Index before = m.num_vertices();
  ASSERT_TRUE(m.replace_star(1, fan));
  EXPECT_EQ(m.num_vertices(), before - 1);
  EXPECT_TRUE(m.is_boundary_vertex(ring.front()));
  EXPECT_TRUE(m.is_boundary_vertex(ring.back()));
  EXPECT_NE(m.find_halfedge(ring.back(), ring.front()), HalfedgeMesh::kInvalid);
  ASSERT_EQ(m.check(), "");
  EXPECT_EQ(euler(m), 1);
}

TEST(HalfedgeMesh, ReplaceStarRefusesBadFillings) {
  HalfedgeMesh m(6, octahedron());
  const auto ring = m.link(4);  // 4 neighbours
  ASSERT_EQ(ring.size(), 4u);
  // wrong orientation
  EXPECT_FALSE(m.replace_star(4, {{ring[0], ring[2], ring[1]}, {ring[0], ring[3], ring[2]}}));
  // too few triangles
  EXPECT_FALSE(m.replace_star(4, {{ring[0], ring[1], ring[2]}}));
  EXPECT_EQ(m.check(), "");
  // the diagonal (ring[0], ring[2]) is new in an octahedron: ok
  EXPECT_TRUE(m.replace_star(4, {{ring[0], ring[1], ring[2]}, {ring[0], ring[2], ring[3]}}));
  EXPECT_EQ(m.check(), "");
  EXPECT_EQ(euler(m), 2);
  // vertex 5 now has the 4 equator vertices again, but the diagonal (ring[0], ring[2]) exists
  const auto ring5 = m.link(5);
  ASSERT_EQ(ring5.size(), 4u);
  std::size_t k = 0;
  while (ring5[k] != ring[0] && ring5[k] != ring[2]) ++k;
  EXPECT_FALSE(m.replace_star(5, {{ring5[k], ring5[(k + 1) % 4], ring5[(k + 2) % 4]},
                                  {ring5[k], ring5[(k + 2) % 4], ring5[(k + 3) % 4]}}));
  EXPECT_EQ(m.check(), "");
}

TEST(HalfedgeMesh, ReplaceStarRefusesFillingsOffTheLinkAndExistingClosingEdges) {
  HalfedgeMesh m(6, octahedron());
  const auto ring = m.link(4);
  ASSERT_EQ(ring.size(), 4u);
  // through v itself, through the far pole 5 (not in the link), across a rim edge reversed
  EXPECT_FALSE(m.replace_star(4, {{ring[0], ring[1], 4}, {ring[0], ring[2], ring[3]}}));
  EXPECT_FALSE(m.replace_star(4, {{ring[0], ring[1], 5}, {ring[0], ring[2], ring[3]}}));
  EXPECT_FALSE(m.replace_star(4, {{ring[1], ring[0], ring[2]}, {ring[0], ring[2], ring[3]}}));
  EXPECT_EQ(m.check(), "");
  EXPECT_EQ(m.num_vertices(), 6u);
  // A triangle fanned around vertex 3: removing boundary vertex 1 would close its chain
  // (2, 3, 0) with the edge 0 -> 2, which is already the boundary edge.
  HalfedgeMesh fan(4, {{0, 1, 3}, {1, 2, 3}, {2, 0, 3}});
  ASSERT_EQ(fan.check(), "");
  const auto chain = fan.link(1);
  ASSERT_EQ(chain, (std::vector<Index>{2, 3, 0}));
  EXPECT_FALSE(fan.replace_star(1, {{chain[0], chain[1], chain[2]}}));
  EXPECT_EQ(fan.check(), "");
  EXPECT_EQ(fan.num_vertices(), 4u);
}

TEST(HalfedgeMesh, GarbageCollectAndPermute) {
  HalfedgeMesh m(16, grid(4));
  auto ring = m.link(5);
  std::vector<Triangle> fan;
  for (std::size_t i = 1; i + 1 < ring.size(); ++i)
    fan.push_back({ring[1], ring[(i + 1) % ring.size()], ring[(i + 2) % ring.size()]});
  ASSERT_TRUE(m.replace_star(5, fan));
  std::vector<Index> map;
  m.garbage_collect(&map);
  EXPECT_EQ(m.check(), "");
  EXPECT_EQ(euler(m), 1);
  std::vector<Index> order(m.vertices_size());
  for (Index k = 0; k < order.size(); ++k) order[k] = static_cast<Index>(order.size() - 1 - k);
  const auto before = m.triangles();
  m.permute_vertices(order);
  EXPECT_EQ(m.check(), "");
  const auto after = m.triangles();
  ASSERT_EQ(before.size(), after.size());
  for (std::size_t f = 0; f < before.size(); ++f)
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(order[after[f][static_cast<std::size_t>(i)]], before[f][static_cast<std::size_t>(i)]);
}

TEST(HalfedgeMesh, RenumberByVerticesKeepsRingsFacesAndFeatures) {
  // An open grid with a few random flips (so that edge and face ids are out of vertex order),
  // one feature edge, and a reversed vertex order.
  HalfedgeMesh m(36, grid(6));
  Rng rng(7);
  for (int k = 0; k < 40; ++k) {
    const Index h = 2 * static_cast<Index>(rng.below(m.halfedges_size() / 2));
    if (m.is_flip_ok(h)) m.flip(h);
  }
  const Index h14_15 = m.find_halfedge(14, 15);
  const Index feature = h14_15 != HalfedgeMesh::kInvalid ? h14_15 : m.halfedge(14);
  m.set_feature_edge(feature, true);
  const Index fa = m.from_vertex(feature), fb = m.to_vertex(feature);
  std::vector<Index> order(m.vertices_size());
  for (Index k = 0; k < order.size(); ++k) order[k] = static_cast<Index>(order.size() - 1 - k);
  m.permute_vertices(order);
  std::vector<std::vector<Index>> links;
  std::vector<Index> first_neighbour;
  for (Index v = 0; v < m.vertices_size(); ++v) {
    links.push_back(m.link(v));
    first_neighbour.push_back(m.to_vertex(m.halfedge(v)));
  }
  std::multiset<Triangle> faces;
  for (const Triangle& t : m.triangles()) faces.insert(t);

  m.renumber_by_vertices();
  EXPECT_EQ(m.check(), "");
  std::multiset<Triangle> renumbered;
  for (const Triangle& t : m.triangles()) renumbered.insert(t);
  EXPECT_EQ(renumbered, faces);  // the same triples, each read from the same first half-edge
  for (Index v = 0; v < m.vertices_size(); ++v) {
    EXPECT_EQ(m.link(v), links[v]) << v;
    EXPECT_EQ(m.to_vertex(m.halfedge(v)), first_neighbour[v]) << v;
  }
  // The feature edge moved with its edge; no other edge is a feature.
  const auto last = static_cast<Index>(order.size() - 1);
  const Index h = m.find_halfedge(last - fa, last - fb);
  ASSERT_NE(h, HalfedgeMesh::kInvalid);
  EXPECT_TRUE(m.is_feature_edge(h));
  int features = 0;
  for (Index e = 0; e < m.halfedges_size(); e += 2) features += m.is_feature_edge(e) ? 1 : 0;
  EXPECT_EQ(features, 1);
  // Vertex 0's outgoing half-edges now come first.
  EXPECT_EQ(HalfedgeMesh::edge_of(m.halfedge(0)), 0U);
}

}  // namespace
}  // namespace isoremesh
