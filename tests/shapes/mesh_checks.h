// Independent topology and geometry checks for the procedural shapes: edges, manifoldness,
// orientation, Euler characteristic, components and boundary loops, computed from the face list
// alone (no half-edge mesh), so the shapes are tested without the code they will feed.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh::test {

struct Topology {
  std::size_t vertices = 0;
  std::size_t edges = 0;
  std::size_t faces = 0;
  std::size_t boundary_edges = 0;
  std::size_t components = 0;  // connected through shared edges
  std::size_t boundary_loops = 0;
  long euler = 0;  // V - E + F
  double min_area = 0.0;
  double mean_area = 0.0;
  double signed_volume = 0.0;  // positive for closed meshes oriented outwards
  std::string problem;         // empty when manifold, consistently oriented and non-degenerate

  //! Genus of a single connected component: χ = 2 - 2g - b.
  [[nodiscard]] long genus() const {
    return (2 * static_cast<long>(components) - euler - static_cast<long>(boundary_loops)) / 2;
  }
};

inline std::size_t find_root(std::vector<std::size_t>& parent, std::size_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

inline Topology analyze(const TriangleMesh& mesh) {
  Topology t;
  t.vertices = mesh.num_vertices();
  t.faces = mesh.num_faces();
  const auto fail = [&](std::string what) {
    if (t.problem.empty()) t.problem = std::move(what);
  };

  // Directed edges (a, b, face), sorted: each must occur once, and its reverse at most once.
  struct Directed {
    Index a, b;
    std::size_t face;
    bool operator<(const Directed& o) const { return a != o.a ? a < o.a : b < o.b; }
  };
  std::vector<Directed> directed;
  directed.reserve(3 * mesh.faces.size());
  std::vector<std::vector<std::size_t>> vertex_faces(mesh.num_vertices());
  double area_sum = 0.0;
  t.min_area = mesh.faces.empty() ? 0.0 : 1e300;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Triangle& tri = mesh.faces[f];
    if (tri[0] >= mesh.num_vertices() || tri[1] >= mesh.num_vertices() || tri[2] >= mesh.num_vertices()) {
      fail("face " + std::to_string(f) + " has an out-of-range index");
      return t;
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      fail("face " + std::to_string(f) + " repeats a vertex");
    const Vec3& p0 = mesh.positions[tri[0]];
    const Vec3& p1 = mesh.positions[tri[1]];
    const Vec3& p2 = mesh.positions[tri[2]];
    const double area = 0.5 * norm(cross(p1 - p0, p2 - p0));
    t.min_area = std::min(t.min_area, area);
    area_sum += area;
    t.signed_volume += dot(p0, cross(p1, p2)) / 6.0;
    for (int i = 0; i < 3; ++i) {
      directed.push_back({tri[std::size_t(i)], tri[std::size_t((i + 1) % 3)], f});
      vertex_faces[tri[std::size_t(i)]].push_back(f);
    }
  }
  t.mean_area = mesh.faces.empty() ? 0.0 : area_sum / static_cast<double>(mesh.faces.size());
  std::sort(directed.begin(), directed.end());
  for (std::size_t k = 1; k < directed.size(); ++k)
    if (directed[k].a == directed[k - 1].a && directed[k].b == directed[k - 1].b)
      fail("directed edge (" + std::to_string(directed[k].a) + ", " + std::to_string(directed[k].b) +
           ") occurs twice: non-manifold or inconsistently oriented");
  const auto find = [&](Index a, Index b) -> const Directed* {
    const auto it = std::lower_bound(directed.begin(), directed.end(), Directed{a, b, 0});
    return it != directed.end() && it->a == a && it->b == b ? &*it : nullptr;
  };

  std::vector<std::size_t> parent(mesh.faces.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  std::vector<Index> boundary_next(mesh.num_vertices(),
                                   kInvalidIndex);  // boundary edge (b, a) where (a, b) has no twin
  for (const Directed& edge : directed) {
    const Directed* twin = find(edge.b, edge.a);
    if (twin == nullptr) {
      ++t.edges;
      ++t.boundary_edges;
      if (boundary_next[edge.b] != kInvalidIndex)
        fail("vertex " + std::to_string(edge.b) + " has two boundary edges leaving it: non-manifold");
      boundary_next[edge.b] = edge.a;
    } else if (edge.a < edge.b) {
      ++t.edges;
      parent[find_root(parent, edge.face)] = find_root(parent, twin->face);
    }
  }
  for (std::size_t f = 0; f < parent.size(); ++f)
    if (find_root(parent, f) == f) ++t.components;

  // Boundary loops: follow the boundary successor until it closes.
  std::vector<bool> seen(mesh.num_vertices(), false);
  for (Index start = 0; start < mesh.num_vertices(); ++start) {
    if (boundary_next[start] == kInvalidIndex || seen[start]) continue;
    ++t.boundary_loops;
    for (Index v = start; !seen[v]; v = boundary_next[v]) {
      seen[v] = true;
      if (boundary_next[v] == kInvalidIndex) {
        fail("open boundary chain at vertex " + std::to_string(v));
        break;
      }
    }
  }

  // Vertex manifoldness: the faces around each vertex form one fan (connected through edges
  // incident to the vertex); every vertex is used.
  for (Index v = 0; v < mesh.num_vertices(); ++v) {
    const auto& around = vertex_faces[v];
    if (around.empty()) {
      fail("vertex " + std::to_string(v) + " is unreferenced");
      continue;
    }
    std::vector<std::pair<Index, std::size_t>> by_neighbour;  // (other vertex, local face)
    for (std::size_t k = 0; k < around.size(); ++k)
      for (Index w : mesh.faces[around[k]])
        if (w != v) by_neighbour.emplace_back(w, k);
    std::sort(by_neighbour.begin(), by_neighbour.end());
    std::vector<std::size_t> fan(around.size());
    std::iota(fan.begin(), fan.end(), std::size_t{0});
    for (std::size_t k = 1; k < by_neighbour.size(); ++k)
      if (by_neighbour[k].first == by_neighbour[k - 1].first)
        fan[find_root(fan, by_neighbour[k].second)] = find_root(fan, by_neighbour[k - 1].second);
    std::size_t fans = 0;
    for (std::size_t k = 0; k < fan.size(); ++k) fans += find_root(fan, k) == k ? 1 : 0;
    if (fans != 1)
      fail("vertex " + std::to_string(v) + " is non-manifold (" + std::to_string(fans) + " fans)");
  }

  t.euler = static_cast<long>(t.vertices) - static_cast<long>(t.edges) + static_cast<long>(t.faces);
  return t;
}

}  // namespace isoremesh::test
