#include "mesh/halfedge_mesh.h"

#include <fmt/core.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "isoremesh/errors.h"
#include "mesh/edge_sort.h"

namespace isoremesh {

namespace {
std::uint64_t edge_key(Index a, Index b) {
  const std::uint64_t lo = std::min(a, b);
  const std::uint64_t hi = std::max(a, b);
  return (lo << 32U) | hi;
}
}  // namespace

HalfedgeMesh::HalfedgeMesh(Index num_vertices, const std::vector<Triangle>& faces) {
  vertex_halfedge_.assign(num_vertices, kInvalid);
  vertex_deleted_.assign(num_vertices, 0);
  const std::size_t nf = faces.size();
  face_halfedge_.resize(nf);
  face_deleted_.assign(nf, 0);

  // Directed face edges, sorted by undirected key (then face), give the edge ids and the pairing.
  struct Directed {
    std::uint64_t key;
    Index from, to, face;
  };
  for (Index f = 0; f < nf; ++f) {
    const Triangle& t = faces[f];
    for (std::size_t i = 0; i < 3; ++i)
      if (t[i] >= num_vertices || t[i] == t[(i + 1) % 3])
        throw InvalidInput(fmt::format("face {} is invalid", f));
  }
  const std::vector<Directed> directed = sorted_edge_records<Directed>(
      num_vertices,
      [&](const auto& emit) {
        for (Index f = 0; f < nf; ++f) {
          const Triangle& t = faces[f];
          for (std::size_t i = 0; i < 3; ++i) {
            const Index a = t[i];
            const Index b = t[(i + 1) % 3];
            emit(Directed{edge_key(a, b), a, b, f});
          }
        }
      },
      [](const Directed& d) { return d.key; });
  {
    // All edges at once (what new_edge would give them one by one: ids in key order, both
    // half-edges unlinked, no face, no feature); halfedge_vertex_ is filled in below.
    std::size_t edges = 0;
    for (std::size_t k = 0; k < directed.size(); ++k)
      edges += k == 0 || directed[k].key != directed[k - 1].key;
    halfedge_vertex_.resize(2 * edges);
    halfedge_next_.assign(2 * edges, kInvalid);
    halfedge_prev_.assign(2 * edges, kInvalid);
    halfedge_face_.assign(2 * edges, kInvalid);
    edge_feature_.assign(edges, 0);
  }
  std::vector<Index> face_edge_halfedge(3 * nf);  // half-edge of local edge i of face f
  auto local_index = [&](const Directed& d) {
    const Triangle& t = faces[d.face];
    for (std::size_t i = 0; i < 3; ++i)
      if (t[i] == d.from) return 3 * static_cast<std::size_t>(d.face) + i;
    return std::size_t{0};
  };
  Index next_halfedge = 0;
  for (std::size_t k = 0; k < directed.size();) {
    std::size_t e = k + 1;
    while (e < directed.size() && directed[e].key == directed[k].key) ++e;
    if (e - k > 2) {
      throw InvalidInput(fmt::format("edge ({}, {}) is shared by {} faces (non-manifold)", directed[k].from,
                                     directed[k].to, e - k));
    }
    if (e - k == 2 && directed[k].from == directed[k + 1].from) {
      throw InvalidInput(
          fmt::format("edge ({}, {}) is used in the same direction by faces {} and {} "
                      "(inconsistent orientation)",
                      directed[k].from, directed[k].to, directed[k].face, directed[k + 1].face));
    }
    const Index h = next_halfedge;
    next_halfedge += 2;
    halfedge_vertex_[h] = directed[k].to;
    halfedge_vertex_[h ^ 1U] = directed[k].from;
    halfedge_face_[h] = directed[k].face;
    face_edge_halfedge[local_index(directed[k])] = h;
    if (e - k == 2) {
      halfedge_face_[h ^ 1U] = directed[k + 1].face;
      face_edge_halfedge[local_index(directed[k + 1])] = h ^ 1U;
    }
    k = e;
  }
  for (Index f = 0; f < nf; ++f) {
    const Index* h = &face_edge_halfedge[3 * static_cast<std::size_t>(f)];
    set_next(h[0], h[1]);
    set_next(h[1], h[2]);
    set_next(h[2], h[0]);
    face_halfedge_[f] = h[0];
    for (int i = 0; i < 3; ++i) vertex_halfedge_[from_vertex(h[i])] = h[i];
  }
  // Boundary half-edges: link each to the boundary half-edge leaving its to-vertex.
  std::vector<Index> boundary_out(num_vertices, kInvalid);
  for (Index h = 0; h < halfedges_size(); ++h) {
    if (!is_boundary_halfedge(h)) continue;
    const Index v = from_vertex(h);
    if (boundary_out[v] != kInvalid)
      throw InvalidInput(fmt::format("vertex {} is non-manifold (two boundary gaps meet there)", v));
    boundary_out[v] = h;
  }
  for (Index h = 0; h < halfedges_size(); ++h) {
    if (!is_boundary_halfedge(h)) continue;
    set_next(h, boundary_out[to_vertex(h)]);
    vertex_halfedge_[from_vertex(h)] = h;
  }
  // Vertex manifoldness: the rotation around v must reach every half-edge leaving v.
  std::vector<Index> out_degree(num_vertices, 0);
  for (Index h = 0; h < halfedges_size(); ++h) ++out_degree[from_vertex(h)];
  for (Index v = 0; v < num_vertices; ++v) {
    if (vertex_halfedge_[v] == kInvalid) continue;
    Index count = 0;
    for_each_outgoing(v, [&](Index) { ++count; });
    if (count != out_degree[v])
      throw InvalidInput(fmt::format("vertex {} is non-manifold (its faces form more than one fan)", v));
  }
}

inline Index HalfedgeMesh::new_edge(Index a, Index b) {
  Index h;
  if (!free_edges_.empty()) {
    h = edge_halfedge(free_edges_.back());
    free_edges_.pop_back();
  } else {
    h = halfedges_size();
    halfedge_vertex_.resize(h + 2);
    halfedge_next_.resize(h + 2, kInvalid);
    halfedge_prev_.resize(h + 2, kInvalid);
    halfedge_face_.resize(h + 2, kInvalid);
    edge_feature_.push_back(0);
  }
  halfedge_vertex_[h] = b;
  halfedge_vertex_[h ^ 1U] = a;
  halfedge_face_[h] = kInvalid;
  halfedge_face_[h ^ 1U] = kInvalid;
  halfedge_next_[h] = halfedge_next_[h ^ 1U] = kInvalid;
  halfedge_prev_[h] = halfedge_prev_[h ^ 1U] = kInvalid;
  edge_feature_[h >> 1U] = 0;
  return h;
}

inline Index HalfedgeMesh::new_face() {
  if (!free_faces_.empty()) {
    const Index f = free_faces_.back();
    free_faces_.pop_back();
    face_deleted_[f] = 0;
    --deleted_faces_;
    return f;
  }
  face_halfedge_.push_back(kInvalid);
  face_deleted_.push_back(0);
  return faces_size() - 1;
}

inline void HalfedgeMesh::delete_edge(Index h) {
  halfedge_vertex_[h] = halfedge_vertex_[h ^ 1U] = kInvalid;
  halfedge_face_[h] = halfedge_face_[h ^ 1U] = kInvalid;
  edge_feature_[h >> 1U] = 0;
  free_edges_.push_back(h >> 1U);
}

inline void HalfedgeMesh::delete_face(Index f) {
  face_deleted_[f] = 1;
  face_halfedge_[f] = kInvalid;
  ++deleted_faces_;
  free_faces_.push_back(f);
}

Index HalfedgeMesh::add_vertex() {
  vertex_halfedge_.push_back(kInvalid);
  vertex_deleted_.push_back(0);
  return vertices_size() - 1;
}

Index HalfedgeMesh::valence(Index v) const {
  Index n = 0;
  for_each_outgoing(v, [&](Index) { ++n; });
  return n;
}

int HalfedgeMesh::feature_valence(Index v) const {
  int n = 0;
  for_each_outgoing(v, [&](Index h) { n += is_feature_edge(h) ? 1 : 0; });
  return n;
}

Index HalfedgeMesh::find_halfedge(Index a, Index b) const {
  const Index start = vertex_halfedge_[a];
  if (start == kInvalid) return kInvalid;
  Index h = start;
  do {
    if (to_vertex(h) == b) return h;
    h = ccw_rotated(h);
  } while (h != start);
  return kInvalid;
}

void HalfedgeMesh::adjust_outgoing(Index v) {
  const Index start = vertex_halfedge_[v];
  if (start == kInvalid) return;
  Index h = start;
  do {
    if (is_boundary_halfedge(h)) {
      vertex_halfedge_[v] = h;
      return;
    }
    h = ccw_rotated(h);
  } while (h != start);
}

bool HalfedgeMesh::is_flip_ok(Index h) const {
  if (is_boundary_edge(h)) return false;
  const Index o = h ^ 1U;
  const Index a = from_vertex(h);
  const Index b = to_vertex(h);
  const Index c = to_vertex(next(h));
  const Index d = to_vertex(next(o));
  if (c == d) return false;
  // Both walks stop early, so that a flip test costs O(1) beside vertices of high valence (fans
  // of CAD and STL meshes) rather than O(valence) for each of a, b and c.
  const auto valence_at_least = [&](Index v, Index k) {
    Index n = 0;
    const Index start = vertex_halfedge_[v];
    Index g = start;
    do {
      if (++n >= k) return true;
      g = ccw_rotated(g);
    } while (g != start);
    return false;
  };
  const auto keeps_degree = [&](Index v) { return valence_at_least(v, is_boundary_vertex(v) ? 3 : 4); };
  if (!keeps_degree(a) || !keeps_degree(b)) return false;
  // Is there an edge c–d? It lies in both rings: walk them in step, until either ends.
  const Index start_c = vertex_halfedge_[c], start_d = vertex_halfedge_[d];
  Index hc = start_c, hd = start_d;
  do {
    if (to_vertex(hc) == d || to_vertex(hd) == c) return false;
    hc = ccw_rotated(hc);
    hd = ccw_rotated(hd);
  } while (hc != start_c && hd != start_d);
  return true;
}

void HalfedgeMesh::flip(Index h) {
  const Index h0 = h;
  const Index h1 = next(h0);
  const Index h2 = next(h1);
  const Index o0 = h ^ 1U;
  const Index o1 = next(o0);
  const Index o2 = next(o1);
  const Index a = to_vertex(h2);
  const Index b = to_vertex(h0);
  const Index c = to_vertex(h1);
  const Index d = to_vertex(o1);
  const Index f1 = face(h0);
  const Index f2 = face(o0);

  halfedge_vertex_[h0] = d;  // h0: c -> d
  halfedge_vertex_[o0] = c;  // o0: d -> c
  set_next(h0, o2);          // f1 = (c, d, b)
  set_next(o2, h1);
  set_next(h1, h0);
  set_next(o0, h2);  // f2 = (d, c, a)
  set_next(h2, o1);
  set_next(o1, o0);
  halfedge_face_[o2] = f1;
  halfedge_face_[h2] = f2;
  face_halfedge_[f1] = h0;
  face_halfedge_[f2] = o0;
  if (vertex_halfedge_[a] == h0) vertex_halfedge_[a] = o1;
  if (vertex_halfedge_[b] == o0) vertex_halfedge_[b] = h1;
}

void HalfedgeMesh::split_face(Index f, Index v) {
  const Index h0 = face_halfedge_[f];
  const Index h1 = next(h0);
  const Index h2 = next(h1);
  const Index a = from_vertex(h0);
  const Index b = from_vertex(h1);
  const Index c = from_vertex(h2);
  const Index ha = new_edge(a, v);
  const Index hb = new_edge(b, v);
  const Index hc = new_edge(c, v);
  const Index f1 = new_face();
  const Index f2 = new_face();
  set_next(h0, hb);  // f = (a, b, v)
  set_next(hb, ha ^ 1U);
  set_next(ha ^ 1U, h0);
  set_next(h1, hc);  // f1 = (b, c, v)
  set_next(hc, hb ^ 1U);
  set_next(hb ^ 1U, h1);
  set_next(h2, ha);  // f2 = (c, a, v)
  set_next(ha, hc ^ 1U);
  set_next(hc ^ 1U, h2);
  halfedge_face_[hb] = halfedge_face_[ha ^ 1U] = f;
  halfedge_face_[h1] = halfedge_face_[hc] = halfedge_face_[hb ^ 1U] = f1;
  halfedge_face_[h2] = halfedge_face_[ha] = halfedge_face_[hc ^ 1U] = f2;
  face_halfedge_[f] = h0;
  face_halfedge_[f1] = h1;
  face_halfedge_[f2] = h2;
  vertex_halfedge_[v] = ha ^ 1U;
}

void HalfedgeMesh::split_edge(Index h, Index v) {
  const Index o = h ^ 1U;
  const Index b = to_vertex(h);
  const bool h_boundary = is_boundary_halfedge(h);
  const bool o_boundary = is_boundary_halfedge(o);
  const Index h_next = next(h);
  const Index o_prev = prev(o);
  const Index n = new_edge(v, b);  // n: v -> b, n ^ 1: b -> v
  edge_feature_[n >> 1U] = edge_feature_[h >> 1U];
  halfedge_vertex_[h] = v;  // h: a -> v, o: v -> a

  if (h_boundary) {
    set_next(h, n);
    set_next(n, h_next);
  } else {  // face (a, b, c) = h, h1, h2 becomes (a, v, c) and (v, b, c)
    const Index h1 = h_next;
    const Index h2 = next(h1);
    const Index c = to_vertex(h1);
    const Index m = new_edge(v, c);
    const Index f = face(h);
    const Index g = new_face();
    set_next(h, m);
    set_next(m, h2);
    set_next(h2, h);
    set_next(n, h1);
    set_next(h1, m ^ 1U);
    set_next(m ^ 1U, n);
    halfedge_face_[m] = f;
    halfedge_face_[n] = halfedge_face_[h1] = halfedge_face_[m ^ 1U] = g;
    face_halfedge_[f] = h;
    face_halfedge_[g] = n;
  }
  if (o_boundary) {
    set_next(o_prev, n ^ 1U);
    set_next(n ^ 1U, o);
  } else {  // face (b, a, d) = o, o1, o2 becomes (v, a, d) and (b, v, d)
    const Index o1 = next(o);
    const Index o2 = next(o1);
    const Index d = to_vertex(o1);
    const Index k = new_edge(d, v);
    const Index f = face(o);
    const Index g = new_face();
    set_next(o, o1);
    set_next(o1, k);
    set_next(k, o);
    set_next(n ^ 1U, k ^ 1U);
    set_next(k ^ 1U, o2);
    set_next(o2, n ^ 1U);
    halfedge_face_[k] = f;
    halfedge_face_[n ^ 1U] = halfedge_face_[k ^ 1U] = halfedge_face_[o2] = g;
    face_halfedge_[f] = o;
    face_halfedge_[g] = n ^ 1U;
  }
  vertex_halfedge_[v] = h_boundary ? n : o;
  if (vertex_halfedge_[b] == o) vertex_halfedge_[b] = n ^ 1U;
}

std::vector<Index> HalfedgeMesh::link(Index v) const {
  std::vector<Index> ring;
  const Index start = vertex_halfedge_[v];
  if (start == kInvalid) return ring;
  if (!is_boundary_halfedge(start)) {
    for_each_outgoing(v, [&](Index h) { ring.push_back(to_vertex(h)); });
    return ring;
  }
  // Boundary: outgoing order is start (v->a), v->c, ..., v->z; the chain is c, ..., z, a.
  for (Index h = ccw_rotated(start); h != start; h = ccw_rotated(h)) ring.push_back(to_vertex(h));
  ring.push_back(to_vertex(start));
  return ring;
}

bool HalfedgeMesh::replace_star(Index v, const std::vector<Triangle>& triangles) {
  const Index start = vertex_halfedge_[v];
  if (start == kInvalid) return false;
  const bool boundary = is_boundary_halfedge(start);
  thread_local std::vector<Index> spokes;  // outgoing half-edges with a face on their left, in ccw order
  spokes.clear();
  for (Index h = boundary ? ccw_rotated(start) : start;;) {
    spokes.push_back(h);
    h = ccw_rotated(h);
    if (h == start) break;
    if (boundary && is_boundary_halfedge(h)) break;
  }
  const std::size_t n_faces = spokes.size();
  const std::size_t n = boundary ? n_faces + 1 : n_faces;  // link vertices
  if (n < 3 || triangles.size() != n - 2) return false;

  // The link w_0..w_{n-1} in link()'s order: w_k = to_vertex(spokes[k]) and, for a boundary
  // vertex, w_{n-1} = a (start = v -> a). The rim half-edge w_k -> w_{k+1} is next(spokes[k]);
  // for a boundary vertex the closing edge w_{n-1} -> w_0 (a -> c) becomes the new boundary.
  // The check and the surgery work on local indices into the link, with n x n tables of the
  // directed edges (a star has a few dozen vertices at most; the tables are reused per thread).
  thread_local std::vector<Index> link_vertices;
  thread_local std::vector<std::array<Index, 3>> local;  // the triangles in local indices
  thread_local std::vector<std::uint8_t> used;           // (i, j) used by a triangle, n x n
  thread_local std::vector<Index> diagonal;              // (i, j) -> created half-edge, n x n
  link_vertices.clear();
  for (Index s : spokes) link_vertices.push_back(to_vertex(s));
  if (boundary) link_vertices.push_back(to_vertex(start));
  auto is_rim = [&](std::size_t i, std::size_t j) {
    return j == i + 1 || (!boundary && i + 1 == n && j == 0);
  };
  auto is_closing = [&](std::size_t i, std::size_t j) { return boundary && i + 1 == n && j == 0; };
  auto local_index = [&](Index x) {
    std::size_t k = 0;
    while (k < n && link_vertices[k] != x) ++k;
    return k;
  };
  // Check that the triangles tile the hole: rim edges once, diagonals once per direction,
  // diagonals new to the mesh, no new face duplicating an existing one. A triangle with a vertex
  // off the link (or v itself) cannot be part of such a tiling: n - 2 triangles whose only
  // unpaired edges form the rim cycle make a disk with every vertex on its boundary.
  used.assign(n * n, 0);
  local.clear();
  for (const Triangle& t : triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;
    std::array<Index, 3> l{};
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t k = local_index(t[i]);
      if (k == n) return false;
      l[i] = static_cast<Index>(k);
    }
    int rim_edges = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t x = l[i], y = l[(i + 1) % 3];
      std::uint8_t& u = used[x * n + y];
      if (u != 0) return false;  // a directed edge twice
      u = 1;
      rim_edges += is_rim(x, y) ? 1 : 0;
    }
    if (rim_edges == 3) {
      // All three edges exist: make sure they don't already bound a face outside the star.
      const Index r = next(spokes[l[0]]);
      const Index outside = face(r ^ 1U);
      if (outside != kInvalid) {
        const auto fv = face_vertices(outside);
        if (std::is_permutation(fv.begin(), fv.end(), t.begin())) return false;
      }
    }
    local.push_back(l);
  }
  // Each rim edge and the closing edge once (every directed edge is used at most once, so a count
  // of the rim edges suffices), every other edge in both directions and new to the mesh.
  std::size_t rim_used = 0;
  for (const std::array<Index, 3>& l : local) {
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t x = l[i], y = l[(i + 1) % 3];
      if (is_rim(x, y)) {
        ++rim_used;
        continue;
      }
      const bool twin_used = used[y * n + x] != 0;
      if (!twin_used && !is_closing(x, y)) return false;
      // The topology guard of the paper: never create an existing edge (one look-up per edge).
      if (twin_used && y < x && !is_rim(y, x)) continue;
      if (find_halfedge(link_vertices[x], link_vertices[y]) != kInvalid) return false;
    }
  }
  if (rim_used != n_faces || (boundary && used[(n - 1) * n] == 0)) return false;

  // --- surgery ---
  thread_local std::vector<Index> rim;            // rim half-edge w_k -> w_{k+1}
  thread_local std::vector<Index> boundary_link;  // link vertices on the boundary
  rim.clear();
  for (Index s : spokes) rim.push_back(next(s));
  boundary_link.clear();
  for (Index w : link_vertices)
    if (is_boundary_vertex(w)) boundary_link.push_back(w);
  Index boundary_in = kInvalid, boundary_out = kInvalid;
  if (boundary) {
    boundary_out = next(start);       // a -> y
    boundary_in = prev(prev(start));  // x -> c, before c -> v
  }
  for (Index s : spokes) delete_face(face(s));
  // The spoke edges in for_each_outgoing's order (from start), which the free list keeps.
  if (boundary) delete_edge(start);
  for (Index s : spokes) delete_edge(s);
  vertex_halfedge_[v] = kInvalid;
  vertex_deleted_[v] = 1;
  ++deleted_vertices_;

  diagonal.assign(n * n, kInvalid);
  auto halfedge_for = [&](std::size_t i, std::size_t j) {
    if (is_rim(i, j)) return rim[i];
    if (const Index d = diagonal[i * n + j]; d != kInvalid) return d;
    const Index h = new_edge(link_vertices[i], link_vertices[j]);
    diagonal[i * n + j] = h;
    diagonal[j * n + i] = h ^ 1U;
    return h;
  };
  for (const std::array<Index, 3>& l : local) {
    const Index f = new_face();
    Index hs[3];
    for (std::size_t i = 0; i < 3; ++i) hs[i] = halfedge_for(l[i], l[(i + 1) % 3]);
    for (int i = 0; i < 3; ++i) {
      set_next(hs[i], hs[(i + 1) % 3]);
      halfedge_face_[hs[i]] = f;
      vertex_halfedge_[from_vertex(hs[i])] = hs[i];
    }
    face_halfedge_[f] = hs[0];
  }
  if (boundary) {
    const Index closing = diagonal[n - 1];  // c -> a (w_0 -> w_{n-1}), boundary
    if (closing == kInvalid) throw std::logic_error("replace_star: the closing edge was not created");
    set_next(boundary_in, closing);
    set_next(closing, boundary_out);
  }
  // Only a link vertex that was on the boundary before is on it now (the closing edge joins two
  // such): the others have no boundary half-edge to point at.
  for (Index w : boundary_link) adjust_outgoing(w);
  return true;
}

void HalfedgeMesh::garbage_collect(std::vector<Index>* vertex_map) {
  const Index nv = vertices_size();
  std::vector<Index> vmap(nv, kInvalid);
  Index live_v = 0;
  for (Index v = 0; v < nv; ++v)
    if (!vertex_deleted_[v]) vmap[v] = live_v++;
  const Index ne = halfedges_size() / 2;
  std::vector<Index> emap(ne, kInvalid);
  Index live_e = 0;
  for (Index e = 0; e < ne; ++e)
    if (halfedge_vertex_[2 * e] != kInvalid) emap[e] = live_e++;
  const Index nf = faces_size();
  std::vector<Index> fmap(nf, kInvalid);
  Index live_f = 0;
  for (Index f = 0; f < nf; ++f)
    if (!face_deleted_[f]) fmap[f] = live_f++;
  auto map_h = [&](Index h) { return h == kInvalid ? kInvalid : 2 * emap[h >> 1U] + (h & 1U); };

  std::vector<Index> vh(live_v);
  for (Index v = 0; v < nv; ++v)
    if (vmap[v] != kInvalid) vh[vmap[v]] = map_h(vertex_halfedge_[v]);
  std::vector<Index> hv(2 * live_e), hn(2 * live_e), hp(2 * live_e), hf(2 * live_e);
  std::vector<std::uint8_t> ef(live_e);
  for (Index e = 0; e < ne; ++e) {
    if (emap[e] == kInvalid) continue;
    ef[emap[e]] = edge_feature_[e];
    for (Index s = 0; s < 2; ++s) {
      const Index h = 2 * e + s;
      const Index nh = 2 * emap[e] + s;
      hv[nh] = vmap[halfedge_vertex_[h]];
      hn[nh] = map_h(halfedge_next_[h]);
      hp[nh] = map_h(halfedge_prev_[h]);
      hf[nh] = halfedge_face_[h] == kInvalid ? kInvalid : fmap[halfedge_face_[h]];
    }
  }
  std::vector<Index> fh(live_f);
  for (Index f = 0; f < nf; ++f)
    if (fmap[f] != kInvalid) fh[fmap[f]] = map_h(face_halfedge_[f]);

  vertex_halfedge_ = std::move(vh);
  vertex_deleted_.assign(live_v, 0);
  halfedge_vertex_ = std::move(hv);
  halfedge_next_ = std::move(hn);
  halfedge_prev_ = std::move(hp);
  halfedge_face_ = std::move(hf);
  edge_feature_ = std::move(ef);
  face_halfedge_ = std::move(fh);
  face_deleted_.assign(live_f, 0);
  deleted_vertices_ = deleted_faces_ = 0;
  free_edges_.clear();
  free_faces_.clear();
  if (vertex_map != nullptr) *vertex_map = std::move(vmap);
}

void HalfedgeMesh::permute_vertices(const std::vector<Index>& order) {
  const Index nv = vertices_size();
  std::vector<Index> new_of(nv);
  for (Index k = 0; k < nv; ++k) new_of[order[k]] = k;
  std::vector<Index> vh(nv);
  std::vector<std::uint8_t> vd(nv);
  for (Index k = 0; k < nv; ++k) {
    vh[k] = vertex_halfedge_[order[k]];
    vd[k] = vertex_deleted_[order[k]];
  }
  vertex_halfedge_ = std::move(vh);
  vertex_deleted_ = std::move(vd);
  for (auto& v : halfedge_vertex_)
    if (v != kInvalid) v = new_of[v];
}

void HalfedgeMesh::renumber_by_vertices() {
  const Index nv = vertices_size();
  const Index ne = halfedges_size() / 2;
  const Index nf = faces_size();
  std::vector<Index> emap(ne, kInvalid);
  std::vector<Index> fmap(nf, kInvalid);
  std::vector<Index> edge_order, face_order;
  edge_order.reserve(ne);
  face_order.reserve(nf);
  for (Index v = 0; v < nv; ++v)
    for_each_outgoing(v, [&](Index h) {
      if (emap[h >> 1U] == kInvalid) {
        emap[h >> 1U] = static_cast<Index>(edge_order.size());
        edge_order.push_back(h >> 1U);
      }
      const Index f = halfedge_face_[h];
      if (f != kInvalid && fmap[f] == kInvalid) {
        fmap[f] = static_cast<Index>(face_order.size());
        face_order.push_back(f);
      }
    });
  // Deleted or unreachable elements (none after garbage_collect) keep their relative order.
  for (Index e = 0; e < ne; ++e)
    if (emap[e] == kInvalid) {
      emap[e] = static_cast<Index>(edge_order.size());
      edge_order.push_back(e);
    }
  for (Index f = 0; f < nf; ++f)
    if (fmap[f] == kInvalid) {
      fmap[f] = static_cast<Index>(face_order.size());
      face_order.push_back(f);
    }
  auto map_h = [&](Index h) { return h == kInvalid ? kInvalid : 2 * emap[h >> 1U] + (h & 1U); };
  for (Index& h : vertex_halfedge_) h = map_h(h);
  std::vector<Index> hv(2 * ne), hn(2 * ne), hp(2 * ne), hf(2 * ne);
  std::vector<std::uint8_t> ef(ne);
  for (Index k = 0; k < ne; ++k) {
    const Index e = edge_order[k];
    ef[k] = edge_feature_[e];
    for (Index s = 0; s < 2; ++s) {
      const Index h = 2 * e + s;
      hv[2 * k + s] = halfedge_vertex_[h];
      hn[2 * k + s] = map_h(halfedge_next_[h]);
      hp[2 * k + s] = map_h(halfedge_prev_[h]);
      hf[2 * k + s] = halfedge_face_[h] == kInvalid ? kInvalid : fmap[halfedge_face_[h]];
    }
  }
  std::vector<Index> fh(nf);
  std::vector<std::uint8_t> fd(nf);
  for (Index k = 0; k < nf; ++k) {
    fh[k] = map_h(face_halfedge_[face_order[k]]);
    fd[k] = face_deleted_[face_order[k]];
  }
  halfedge_vertex_ = std::move(hv);
  halfedge_next_ = std::move(hn);
  halfedge_prev_ = std::move(hp);
  halfedge_face_ = std::move(hf);
  edge_feature_ = std::move(ef);
  face_halfedge_ = std::move(fh);
  face_deleted_ = std::move(fd);
  for (Index& e : free_edges_) e = emap[e];
  for (Index& f : free_faces_) f = fmap[f];
}

std::vector<Triangle> HalfedgeMesh::triangles() const {
  std::vector<Triangle> out;
  out.reserve(num_faces());
  for (Index f = 0; f < faces_size(); ++f)
    if (!face_deleted_[f]) out.push_back(face_vertices(f));
  return out;
}

std::string HalfedgeMesh::check() const {
  const Index nh = halfedges_size();
  std::vector<Index> out_degree(vertices_size(), 0);
  std::vector<std::uint64_t> keys;
  for (Index h = 0; h < nh; ++h) {
    if (is_deleted_halfedge(h)) {
      if (!is_deleted_halfedge(h ^ 1U)) return fmt::format("half-edge {} deleted but not its twin", h);
      continue;
    }
    if (to_vertex(h) == from_vertex(h)) return fmt::format("half-edge {} is a loop", h);
    if (is_deleted_vertex(to_vertex(h))) return fmt::format("half-edge {} ends at a deleted vertex", h);
    if (prev(next(h)) != h) return fmt::format("half-edge {}: prev(next) != self", h);
    if (from_vertex(next(h)) != to_vertex(h)) return fmt::format("half-edge {}: next does not continue", h);
    if (face(next(h)) != face(h)) return fmt::format("half-edge {}: next lies in another face", h);
    if (is_boundary_halfedge(h) && is_boundary_halfedge(h ^ 1U))
      return fmt::format("edge {} has no face", h >> 1U);
    ++out_degree[from_vertex(h)];
    if ((h & 1U) == 0) keys.push_back(edge_key(from_vertex(h), to_vertex(h)));
  }
  std::sort(keys.begin(), keys.end());
  if (std::adjacent_find(keys.begin(), keys.end()) != keys.end()) {
    const auto dup = *std::adjacent_find(keys.begin(), keys.end());
    return fmt::format("duplicate edge ({}, {})", dup >> 32U, dup & 0xffffffffU);
  }
  for (Index f = 0; f < faces_size(); ++f) {
    if (is_deleted_face(f)) continue;
    const Index h = face_halfedge_[f];
    if (h == kInvalid || face(h) != f) return fmt::format("face {} has a bad half-edge", f);
    if (next(next(next(h))) != h) return fmt::format("face {} is not a triangle", f);
  }
  for (Index v = 0; v < vertices_size(); ++v) {
    if (is_deleted_vertex(v) || vertex_halfedge_[v] == kInvalid) {
      if (!is_deleted_vertex(v) && out_degree[v] != 0) return fmt::format("vertex {} lost its half-edge", v);
      continue;
    }
    const Index h0 = vertex_halfedge_[v];
    if (is_deleted_halfedge(h0) || from_vertex(h0) != v)
      return fmt::format("vertex {}: bad outgoing half-edge", v);
    Index count = 0;
    bool boundary_seen = false;
    Index h = h0;
    do {
      if (is_boundary_halfedge(h)) boundary_seen = true;
      ++count;
      h = ccw_rotated(h);
    } while (h != h0 && count <= out_degree[v]);
    if (count != out_degree[v]) return fmt::format("vertex {} is non-manifold", v);
    if (boundary_seen && !is_boundary_halfedge(h0))
      return fmt::format("boundary vertex {} does not start at its boundary half-edge", v);
  }
  return {};
}

}  // namespace isoremesh
