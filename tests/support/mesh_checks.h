// Independent, simple checks for tests: topology of a triangle soup (components, Euler
// characteristic, boundary loops) computed without the library's own metrics.
#pragma once

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh::testing {

struct SoupTopology {
  std::size_t components = 0;
  long euler = 0;
  std::size_t boundary_edges = 0;
  std::size_t boundary_loops = 0;
  bool manifold_oriented = true;  // every directed edge at most once, every edge <= 2 faces
  std::multiset<std::pair<long, std::size_t>> per_component;  // (euler, boundary loops)
};

inline SoupTopology soup_topology(const std::vector<Triangle>& faces, std::size_t num_vertices) {
  SoupTopology out;
  std::vector<Index> parent(num_vertices);
  std::iota(parent.begin(), parent.end(), Index{0});
  auto find = [&](Index v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::map<std::pair<Index, Index>, int> directed;
  std::set<Index> used;
  for (const auto& t : faces)
    for (int i = 0; i < 3; ++i) {
      const Index a = t[static_cast<std::size_t>(i)], b = t[static_cast<std::size_t>((i + 1) % 3)];
      used.insert(a);
      parent[find(a)] = find(b);
      if (++directed[{a, b}] > 1) out.manifold_oriented = false;
    }
  std::map<Index, long> v_count, e_count, f_count;
  std::map<Index, std::size_t> loops;
  for (Index v : used) ++v_count[find(v)];
  for (const auto& t : faces) ++f_count[find(t[0])];
  std::vector<std::pair<Index, Index>> boundary;
  for (const auto& [e, n] : directed) {
    const bool twin = directed.count({e.second, e.first}) != 0;
    if (!twin) boundary.push_back(e);
    if (!twin || e.first < e.second) ++e_count[find(e.first)];
  }
  out.boundary_edges = boundary.size();
  // Boundary loops: union boundary edges' endpoints among boundary vertices.
  std::vector<Index> bparent(num_vertices);
  std::iota(bparent.begin(), bparent.end(), Index{0});
  auto bfind = [&](Index v) {
    while (bparent[v] != v) v = bparent[v] = bparent[bparent[v]];
    return v;
  };
  std::set<Index> bverts;
  for (const auto& [a, b] : boundary) {
    bparent[bfind(a)] = bfind(b);
    bverts.insert(a);
    bverts.insert(b);
  }
  std::set<Index> broots;
  for (Index v : bverts)
    if (broots.insert(bfind(v)).second) ++loops[find(v)];
  out.boundary_loops = broots.size();
  for (const auto& [root, nv] : v_count) {
    const long chi = nv - e_count[root] + f_count[root];
    out.euler += chi;
    out.per_component.insert({chi, loops[root]});
    ++out.components;
  }
  return out;
}

inline bool same_soup_topology(const SoupTopology& a, const SoupTopology& b) {
  return a.components == b.components && a.euler == b.euler && a.boundary_loops == b.boundary_loops &&
         a.per_component == b.per_component;
}

}  // namespace isoremesh::testing
