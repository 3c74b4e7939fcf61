// The evolving mesh E: a compact half-edge mesh with index handles and flat arrays (in the
// style of pmp-library). Half-edges come in pairs, opposite(h) == h ^ 1; a boundary half-edge
// has no face. Elements are deleted lazily and removed by garbage_collect().
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh {

class HalfedgeMesh {
 public:
  static constexpr Index kInvalid = kInvalidIndex;

  HalfedgeMesh() = default;
  //! Builds the mesh from consistently oriented triangles over vertices [0, num_vertices).
  //! Throws InvalidInput if an edge has more than two faces, orientation is inconsistent, or a
  //! vertex is non-manifold. Unreferenced vertices become isolated vertices.
  HalfedgeMesh(Index num_vertices, const std::vector<Triangle>& faces);

  // --- sizes (including deleted elements) ---------------------------------------------------
  [[nodiscard]] Index vertices_size() const { return static_cast<Index>(vertex_halfedge_.size()); }
  [[nodiscard]] Index halfedges_size() const { return static_cast<Index>(halfedge_vertex_.size()); }
  [[nodiscard]] Index faces_size() const { return static_cast<Index>(face_halfedge_.size()); }
  [[nodiscard]] Index num_vertices() const { return vertices_size() - deleted_vertices_; }
  [[nodiscard]] Index num_faces() const { return faces_size() - deleted_faces_; }

  // --- connectivity --------------------------------------------------------------------------
  //! An outgoing half-edge of v; for a boundary vertex the outgoing boundary half-edge.
  [[nodiscard]] Index halfedge(Index v) const { return vertex_halfedge_[v]; }
  [[nodiscard]] Index to_vertex(Index h) const { return halfedge_vertex_[h]; }
  [[nodiscard]] Index from_vertex(Index h) const { return halfedge_vertex_[h ^ 1U]; }
  [[nodiscard]] Index next(Index h) const { return halfedge_next_[h]; }
  [[nodiscard]] Index prev(Index h) const { return halfedge_prev_[h]; }
  [[nodiscard]] static Index opposite(Index h) { return h ^ 1U; }
  [[nodiscard]] Index face(Index h) const { return halfedge_face_[h]; }
  [[nodiscard]] Index face_halfedge(Index f) const { return face_halfedge_[f]; }
  //! Counter-clockwise rotation of an outgoing half-edge around its from-vertex.
  [[nodiscard]] Index ccw_rotated(Index h) const { return opposite(prev(h)); }
  //! Clockwise rotation of an outgoing half-edge around its from-vertex.
  [[nodiscard]] Index cw_rotated(Index h) const { return next(opposite(h)); }
  [[nodiscard]] static Index edge_of(Index h) { return h >> 1U; }
  [[nodiscard]] static Index edge_halfedge(Index e) { return e << 1U; }

  [[nodiscard]] bool is_boundary_halfedge(Index h) const { return halfedge_face_[h] == kInvalid; }
  [[nodiscard]] bool is_boundary_edge(Index h) const {
    return is_boundary_halfedge(h) || is_boundary_halfedge(h ^ 1U);
  }
  [[nodiscard]] bool is_boundary_vertex(Index v) const {
    const Index h = vertex_halfedge_[v];
    return h != kInvalid && is_boundary_halfedge(h);
  }
  [[nodiscard]] bool is_isolated(Index v) const { return vertex_halfedge_[v] == kInvalid; }
  [[nodiscard]] bool is_deleted_vertex(Index v) const { return vertex_deleted_[v] != 0; }
  [[nodiscard]] bool is_deleted_face(Index f) const { return face_deleted_[f] != 0; }
  [[nodiscard]] bool is_deleted_halfedge(Index h) const { return halfedge_vertex_[h] == kInvalid; }

  [[nodiscard]] std::array<Index, 3> face_vertices(Index f) const {
    const Index h = face_halfedge_[f];
    return {from_vertex(h), to_vertex(h), to_vertex(next(h))};
  }
  [[nodiscard]] Index valence(Index v) const;
  //! The half-edge a->b, or kInvalid if there is no edge between a and b. O(valence of a).
  [[nodiscard]] Index find_halfedge(Index a, Index b) const;

  //! Calls fn(h) for each outgoing half-edge of v, counter-clockwise, starting at halfedge(v)
  //! (so a boundary vertex starts at its boundary half-edge and ends at the one before it).
  template <class Fn>
  void for_each_outgoing(Index v, Fn&& fn) const {
    const Index start = vertex_halfedge_[v];
    if (start == kInvalid) return;
    Index h = start;
    do {
      fn(h);
      h = ccw_rotated(h);
    } while (h != start);
  }

  // --- feature edges (crease and boundary edges of E; never flipped) ------------------------
  [[nodiscard]] bool is_feature_edge(Index h) const { return edge_feature_[h >> 1U] != 0; }
  void set_feature_edge(Index h, bool feature) { edge_feature_[h >> 1U] = feature ? 1 : 0; }
  //! Number of feature edges at v (boundary edges are features only if tagged).
  [[nodiscard]] int feature_valence(Index v) const;

  // --- topological operations ----------------------------------------------------------------
  //! True if the interior edge of h can be flipped without creating a duplicate edge (the two
  //! opposite vertices are not already joined) and without degenerating (distinct opposite
  //! vertices, interior endpoints keep valence >= 3, boundary endpoints keep a face).
  [[nodiscard]] bool is_flip_ok(Index h) const;
  //! Flips the edge of h (precondition: is_flip_ok; callers never flip feature edges). With
  //! faces (a,b,c) on h = a->b and (b,a,d) on its opposite, afterwards h = c->d.
  void flip(Index h);

  //! Adds a vertex (no connectivity) and returns it.
  Index add_vertex();
  //! Splits face f into three faces around the new vertex v (isolated before the call).
  void split_face(Index f, Index v);
  //! Splits the edge of h at the new vertex v (isolated before the call): each incident face
  //! is split in two. Afterwards h ends at v.
  void split_edge(Index h, Index v);

  //! Removes v and its incident faces and fills the hole with the given triangles (each over
  //! vertices of v's link, consistently oriented with the removed faces). Returns false and
  //! changes nothing if the triangles do not exactly fill the hole or would create a
  //! duplicate edge. For a boundary vertex the triangles fill the link chain and its closing
  //! edge becomes a boundary edge.
  bool replace_star(Index v, const std::vector<Triangle>& triangles);

  //! The link of v as ordered vertices, so that v's faces are (v, w_i, w_{i+1}): for an
  //! interior vertex the cycle w_0..w_{n-1} in counter-clockwise order (w_i = to_vertex of the
  //! i-th outgoing half-edge from halfedge(v)); for a boundary vertex the open chain from the
  //! boundary neighbour before v (c, with boundary c->v) to the one after v (a, with v->a).
  //! The polygon w_0..w_{n-1} is counter-clockwise; for a boundary vertex its closing edge
  //! w_{n-1} -> w_0 becomes the new boundary when v is removed.
  [[nodiscard]] std::vector<Index> link(Index v) const;

  //! Removes deleted elements. vertex_map (optional) receives old -> new vertex index, or
  //! kInvalid for deleted vertices.
  void garbage_collect(std::vector<Index>* vertex_map = nullptr);
  //! Renumbers vertices: new vertex k = old vertex order[k] (a permutation of live vertices,
  //! after garbage_collect).
  void permute_vertices(const std::vector<Index>& order);
  //! Renumbers edges and faces by first appearance around the vertices in vertex order (after
  //! garbage_collect), so that walks around nearby vertices touch nearby half-edges. Each
  //! vertex keeps its outgoing half-edge, each face its first half-edge and each edge its
  //! orientation: rings, links and face triples read exactly as before.
  void renumber_by_vertices();

  //! Current faces as vertex triples (live faces only, in face order).
  [[nodiscard]] std::vector<Triangle> triangles() const;
  //! Checks every connectivity invariant; returns an empty string or a description of the
  //! first violation. For tests and debug builds.
  [[nodiscard]] std::string check() const;

 private:
  Index new_edge(Index a, Index b);  // half-edges a->b and b->a, returns a->b
  Index new_face();
  void set_next(Index h, Index n) {
    halfedge_next_[h] = n;
    halfedge_prev_[n] = h;
  }
  void adjust_outgoing(Index v);  // make halfedge(v) the boundary one if v is on the boundary
  void delete_edge(Index h);
  void delete_face(Index f);

  std::vector<Index> vertex_halfedge_;
  std::vector<std::uint8_t> vertex_deleted_;
  std::vector<Index> halfedge_vertex_;  // to-vertex; kInvalid when deleted
  std::vector<Index> halfedge_next_;
  std::vector<Index> halfedge_prev_;
  std::vector<Index> halfedge_face_;
  std::vector<std::uint8_t> edge_feature_;  // per edge (h >> 1)
  std::vector<Index> face_halfedge_;
  std::vector<std::uint8_t> face_deleted_;
  Index deleted_vertices_ = 0;
  Index deleted_faces_ = 0;
  std::vector<Index> free_edges_;  // deleted edges, reused by new_edge
  std::vector<Index> free_faces_;  // deleted faces, reused by new_face
};

}  // namespace isoremesh
