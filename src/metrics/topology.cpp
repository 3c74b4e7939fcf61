// Topology of an arbitrary triangle soup (Table 1 bookkeeping, §12): components, boundary loops,
// Euler characteristic and genus per component, manifoldness and orientation. Everything is read
// from one sorted edge-incidence table and union-find passes, so it is O(n log n) and tolerates
// any input: out-of-range indices, repeated indices, non-manifold elements, NaN coordinates.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "isoremesh/metrics.h"
#include "metrics/edge_table.h"
#include "metrics/union_find.h"

namespace isoremesh {

namespace {

constexpr Index kNone = kInvalidIndex;

// A face whose area is negligible against its longest side squared; 1e-12 sits far below any
// real sliver (it corresponds to an angle of about 1e-12 rad) yet above rounding noise.
bool has_zero_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l2 = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
  return norm(cross(b - a, c - a)) <= 1e-12 * l2;
}

Index corner_of(const Triangle& t, Index v) {
  for (Index j = 0; j < 3; ++j)
    if (t[j] == v) return j;
  return 0;  // unreachable for an incidence of this face
}

}  // namespace

Topology compute_topology(const TriangleMesh& mesh) {
  using metrics::FaceKind;
  Topology topo;
  const std::size_t nv = mesh.positions.size();
  const std::size_t nf = mesh.faces.size();
  topo.vertices = nv;
  topo.faces = nf;

  // --- faces: classification, references, degeneracy -------------------------------------------
  std::vector<FaceKind> kind(nf);
  std::vector<char> referenced(nv, 0);
  std::size_t valid_faces = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle& t = mesh.faces[f];
    kind[f] = metrics::classify_face(t, nv);
    if (kind[f] == FaceKind::kInvalidIndex) {
      ++topo.invalid_faces;
      continue;
    }
    for (const Index v : t) referenced[v] = 1;
    if (kind[f] == FaceKind::kRepeatedIndex) {
      ++topo.repeated_index_faces;
      ++topo.degenerate_faces;
      continue;
    }
    ++valid_faces;
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    if (is_finite(a) && is_finite(b) && is_finite(c) && has_zero_area(a, b, c)) ++topo.degenerate_faces;
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    ++topo.referenced_vertices;
    if (!is_finite(mesh.positions[v])) ++topo.nonfinite_vertices;
  }
  topo.unreferenced_vertices = nv - topo.referenced_vertices;

  {  // duplicates: faces over the same vertex set, whatever their orientation
    // The sorted vertex triples, grouped by their smallest vertex (a counting sort), then each
    // group sorted: equal triples fall into one group, so adjacent equal ones are counted as in
    // one sort of all, without its O(n log n) comparisons.
    auto sorted_triple = [&](std::size_t f) {
      Triangle t = mesh.faces[f];
      if (t[0] > t[1]) std::swap(t[0], t[1]);
      if (t[1] > t[2]) std::swap(t[1], t[2]);
      if (t[0] > t[1]) std::swap(t[0], t[1]);
      return t;
    };
    std::vector<std::size_t> start(nv + 1, 0);
    for (std::size_t f = 0; f < nf; ++f)
      if (kind[f] != FaceKind::kInvalidIndex) ++start[sorted_triple(f)[0] + std::size_t{1}];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<Triangle> sorted(start[nv]);
    {
      std::vector<std::size_t> fill(start.begin(), start.end() - 1);
      for (std::size_t f = 0; f < nf; ++f) {
        if (kind[f] == FaceKind::kInvalidIndex) continue;
        const Triangle t = sorted_triple(f);
        sorted[fill[t[0]]++] = t;
      }
    }
    for (std::size_t v = 0; v < nv; ++v) {
      Triangle* first = sorted.data() + start[v];
      Triangle* last = sorted.data() + start[v + 1];
      if (last - first > 32) {
        std::sort(first, last);
      } else {
        for (Triangle* i = first + 1; i < last; ++i)
          for (Triangle* j = i; j != first && *j < j[-1]; --j) std::swap(*j, j[-1]);
      }
      for (Triangle* i = first + 1; i < last; ++i)
        if (*i == i[-1]) ++topo.duplicate_faces;
    }
  }

  // --- components: faces connected through shared vertices -------------------------------------
  metrics::UnionFind vertex_sets(nv);
  for (std::size_t f = 0; f < nf; ++f) {
    if (kind[f] == FaceKind::kInvalidIndex) continue;
    const Triangle& t = mesh.faces[f];
    vertex_sets.unite(t[0], t[1]);
    vertex_sets.unite(t[1], t[2]);
  }
  std::vector<Index> component_of_root(nv, kNone);
  std::vector<Index> face_component(nf, kNone);
  for (std::size_t f = 0; f < nf; ++f) {
    if (kind[f] == FaceKind::kInvalidIndex) continue;
    const std::size_t root = vertex_sets.find(mesh.faces[f][0]);
    if (component_of_root[root] == kNone) component_of_root[root] = static_cast<Index>(topo.components++);
    face_component[f] = component_of_root[root];
  }
  const std::size_t nc = topo.components;
  auto vertex_component = [&](Index v) { return component_of_root[vertex_sets.find(v)]; };

  std::vector<long> comp_v(nc, 0);
  std::vector<long> comp_e(nc, 0);
  std::vector<long> comp_f(nc, 0);
  std::vector<char> comp_broken(nc, 0);  // genus undefined: non-manifold, non-orientable, ...
  topo.component_faces.assign(nc, 0);
  topo.component_vertices.assign(nc, 0);
  topo.component_boundary_loops.assign(nc, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    const Index c = vertex_component(static_cast<Index>(v));
    ++comp_v[c];
    ++topo.component_vertices[c];
  }
  for (std::size_t f = 0; f < nf; ++f) {
    if (kind[f] == FaceKind::kInvalidIndex) continue;
    ++topo.component_faces[face_component[f]];
    if (kind[f] == FaceKind::kValid)
      ++comp_f[face_component[f]];
    else
      comp_broken[face_component[f]] = 1;
  }

  // --- edges: manifoldness, orientation, fans, boundary ----------------------------------------
  const std::vector<metrics::EdgeIncidence> table = metrics::sorted_edge_incidences(mesh);
  metrics::UnionFind corner_sets(3 * nf);  // corners of one vertex in one fan
  metrics::ParityUnionFind flips(nf);      // bit = "this face would have to be flipped"
  metrics::UnionFind boundary_sets(nv);
  std::vector<char> on_boundary(nv, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (kind[f] != FaceKind::kRepeatedIndex) continue;
    const Triangle& t = mesh.faces[f];  // corners of the same vertex in (a, a, b) are one fan
    for (std::size_t i = 0; i < 3; ++i)
      if (t[i] == t[(i + 1) % 3]) corner_sets.unite(3 * f + i, 3 * f + (i + 1) % 3);
  }
  for (std::size_t begin = 0; begin < table.size();) {
    std::size_t end = begin + 1;
    while (end < table.size() && table[end].key == table[begin].key) ++end;
    const std::size_t count = end - begin;
    const metrics::EdgeIncidence& first = table[begin];
    const Index lo = first.low();
    const Index hi = first.high();
    const Index comp = face_component[first.face];
    ++topo.edges;
    ++comp_e[comp];
    if (count == 1) {
      ++topo.boundary_edges;
      boundary_sets.unite(lo, hi);
      on_boundary[lo] = on_boundary[hi] = 1;
    } else if (count > 2) {
      ++topo.non_manifold_edges;
      comp_broken[comp] = 1;
    } else {
      const metrics::EdgeIncidence& second = table[begin + 1];
      if (first.forward == second.forward) ++topo.inconsistent_edges;
      if (!flips.unite(first.face, second.face, first.forward == second.forward)) {
        topo.orientable = false;
        comp_broken[comp] = 1;
      }
    }
    if (count >= 2) {  // the faces of an interior edge share a fan at both of its ends
      const Triangle& t0 = mesh.faces[first.face];
      for (std::size_t k = begin + 1; k < end; ++k) {
        const Triangle& tk = mesh.faces[table[k].face];
        for (const Index v : {lo, hi})
          corner_sets.unite(3 * std::size_t{first.face} + corner_of(t0, v),
                            3 * std::size_t{table[k].face} + corner_of(tk, v));
      }
    }
    begin = end;
  }
  topo.edge_manifold = topo.non_manifold_edges == 0;
  topo.oriented = topo.inconsistent_edges == 0;

  {  // a vertex is manifold if all its corners lie in one fan
    std::vector<std::size_t> fan(nv, ~std::size_t{0});
    std::vector<char> non_manifold(nv, 0);
    for (std::size_t f = 0; f < nf; ++f) {
      if (kind[f] == FaceKind::kInvalidIndex) continue;
      for (std::size_t i = 0; i < 3; ++i) {
        const Index v = mesh.faces[f][i];
        const std::size_t root = corner_sets.find(3 * f + i);
        if (fan[v] == ~std::size_t{0})
          fan[v] = root;
        else if (fan[v] != root && !non_manifold[v]) {
          non_manifold[v] = 1;
          ++topo.non_manifold_vertices;
          comp_broken[face_component[f]] = 1;
        }
      }
    }
    topo.vertex_manifold = topo.non_manifold_vertices == 0;
  }

  {  // boundary loops: components of the boundary-edge graph
    std::vector<char> counted(nv, 0);
    for (std::size_t v = 0; v < nv; ++v) {
      if (!on_boundary[v]) continue;
      const std::size_t root = boundary_sets.find(v);
      if (counted[root]) continue;
      counted[root] = 1;
      ++topo.boundary_loops;
      ++topo.component_boundary_loops[vertex_component(static_cast<Index>(v))];
    }
  }

  // --- Euler characteristic and genus ------------------------------------------------------------
  topo.euler_characteristic = static_cast<long>(topo.referenced_vertices) - static_cast<long>(topo.edges) +
                              static_cast<long>(valid_faces);
  topo.component_euler_characteristic.assign(nc, 0);
  topo.component_genus.assign(nc, -1);
  bool genus_defined = true;
  topo.genus = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    const long chi = comp_v[c] - comp_e[c] + comp_f[c];
    topo.component_euler_characteristic[c] = chi;
    const long twice_genus = 2 - chi - static_cast<long>(topo.component_boundary_loops[c]);
    if (comp_broken[c] || twice_genus < 0 || twice_genus % 2 != 0) {
      genus_defined = false;
      continue;
    }
    topo.component_genus[c] = twice_genus / 2;
    topo.genus += twice_genus / 2;
  }
  if (!genus_defined) topo.genus = -1;
  return topo;
}

bool same_topology(const Topology& a, const Topology& b) {
  if (a.components != b.components || a.boundary_loops != b.boundary_loops ||
      a.euler_characteristic != b.euler_characteristic)
    return false;
  auto signature = [](const Topology& t) {
    std::vector<std::pair<long, std::size_t>> s;
    for (std::size_t c = 0; c < t.component_genus.size(); ++c)
      s.emplace_back(t.component_genus[c],
                     c < t.component_boundary_loops.size() ? t.component_boundary_loops[c] : 0);
    std::sort(s.begin(), s.end());
    return s;
  };
  return signature(a) == signature(b);
}

}  // namespace isoremesh
