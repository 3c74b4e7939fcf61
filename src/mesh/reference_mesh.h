// The reference mesh R of the paper (§3): the input after pre-processing, read-only afterwards.
// Flat arrays with face-edge adjacency, so that walks over the surface (relocation, sampling)
// need no hashing. Local edge i of face f runs from corner i to corner (i+1)%3.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh {

//! Encodes "local edge i of face f" as 3f+i.
constexpr Index face_edge(Index f, int i) { return 3 * f + static_cast<Index>(i); }
constexpr Index face_of(Index fe) { return fe / 3; }
constexpr int edge_of(Index fe) { return static_cast<int>(fe % 3); }

//! A backbone of the feature skeleton (paper §3.1): a chain of feature edges. Open backbones run
//! from a corner to a corner (possibly the same one); closed backbones are loops without corners
//! (their last vertex connects back to the first). Each edge is also given as a face edge 3f+i
//! of R between vertices[k] and vertices[k+1], in either direction (on a boundary, the only one).
struct Backbone {
  std::vector<Index> vertices;
  std::vector<Index> edges;  //!< edges.size() == vertices.size() - 1 (open) or vertices.size() (closed)
  bool closed = false;
};

//! The angle (radians) by which backbone `bb` of R turns at its vertex k: between the edges into
//! and out of it; 0 at the ends of an open backbone.
double backbone_turn(const std::vector<Vec3>& positions, const Backbone& bb, std::size_t k);

struct FeatureSkeleton {
  std::vector<Backbone> backbones;
  std::vector<Index> corners;  //!< distinct corner vertices, ascending
  std::size_t open_backbones = 0;
  std::size_t feature_edges = 0;
};

struct ReferenceMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> faces;
  //! across[3f+i]: the face edge 3g+j on the other side of local edge i of f, or kInvalidIndex on
  //! the boundary.
  std::vector<Index> across;
  //! One incident face per vertex (kInvalidIndex for unreferenced vertices).
  std::vector<Index> vertex_face;
  std::vector<Vec3> face_normals;  //!< unit normals (zero for degenerate faces)
  std::vector<double> face_areas;
  std::vector<Vec3> vertex_normals;  //!< angle-weighted pseudo-normals (pre-processing)
  std::vector<double> density;       //!< per vertex, > 0; all 1 for uniform remeshing
  //! feature[3f+i] != 0 when local edge i of f is a feature (crease or boundary) edge.
  std::vector<std::uint8_t> feature;
  //! Backbones and corners, built from `feature` in pre-processing.
  FeatureSkeleton skeleton;
  //! Per face, or empty: nonzero where the face takes no surface samples (the tip faces of narrow
  //! wedges between two feature lines, mark_kink_wedges; set after the density, before resampling).
  std::vector<std::uint8_t> sample_free;
  //! For each reference face, the input face it came from (pre-processing permutes faces), and
  //! for each reference vertex the input vertex.
  std::vector<Index> input_face;
  std::vector<Index> input_vertex;
  //! Sliced references only (ALGORITHM.md §11), else empty: the barycentric coordinates of the
  //! three corners of face f in its input face input_face[f] (a sliced face lies inside it).
  std::vector<std::array<std::array<double, 3>, 3>> input_corner_bary;
  double bbox_diagonal = 0.0;

  //! Builds positions, faces, adjacency, face normals and areas, and the bounding box from a
  //! validated manifold, consistently oriented mesh. Density defaults to 1, no feature edges
  //! except the boundary, identity input maps. Vertex normals are left for pre-processing.
  static ReferenceMesh build(const TriangleMesh& mesh);
  //! The same with the adjacency `across` given (as validate_mesh returns it for `mesh`), so
  //! that the edges are not grouped again; an `across` of another size is ignored.
  static ReferenceMesh build(const TriangleMesh& mesh, std::vector<Index> across);

  [[nodiscard]] Index num_vertices() const { return static_cast<Index>(positions.size()); }
  [[nodiscard]] Index num_faces() const { return static_cast<Index>(faces.size()); }
  [[nodiscard]] bool is_boundary_edge(Index fe) const { return across[fe] == kInvalidIndex; }
  [[nodiscard]] bool is_feature_edge(Index fe) const { return feature[fe] != 0; }
  [[nodiscard]] Vec3 corner(Index f, int i) const { return positions[faces[f][static_cast<std::size_t>(i)]]; }

  //! Position of a surface point; bit-for-bit reproducible (fixed evaluation order).
  [[nodiscard]] Vec3 point(const SurfacePoint& p) const {
    const Triangle& t = faces[p.face];
    return p.bary[0] * positions[t[0]] + p.bary[1] * positions[t[1]] + p.bary[2] * positions[t[2]];
  }
  //! Density at a surface point (linear interpolation of the vertex densities).
  [[nodiscard]] double density_at(const SurfacePoint& p) const {
    const Triangle& t = faces[p.face];
    return p.bary[0] * density[t[0]] + p.bary[1] * density[t[1]] + p.bary[2] * density[t[2]];
  }
  //! The same point as a reference into the input face it lies in (input_face, and the
  //! barycentric coordinates composed with input_corner_bary when R is sliced). A coordinate
  //! that is exactly 1 at an input corner stays exactly 1.
  [[nodiscard]] SurfacePoint to_input(const SurfacePoint& p) const;
  //! The surface point of vertex v (an identity reference into one incident face).
  [[nodiscard]] SurfacePoint vertex_point(Index v) const;

  //! Reorders faces (new face k = old face order[k]) and vertices (new vertex k = old vertex
  //! vertex_order[k]), keeping every per-element array consistent. Used by pre-processing.
  void permute(const std::vector<Index>& face_order, const std::vector<Index>& vertex_order);
};

}  // namespace isoremesh
