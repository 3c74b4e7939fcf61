// The evolving mesh E of the paper: connectivity plus, for every vertex, its surface point on
// the reference mesh R. Positions are always derived from the surface points (invariant I0 of
// ALGORITHM.md), never moved on their own.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/halfedge_mesh.h"
#include "mesh/reference_mesh.h"

namespace isoremesh {

enum VertexFlag : std::uint8_t {
  kVertexOld = 1,      //!< an original vertex of R still waiting to be deleted (resampling)
  kVertexKeep = 2,     //!< an original vertex that must stay (corner, snapped feature sample)
  kVertexFeature = 4,  //!< lies on a feature line of R (skeleton sample or corner)
  kVertexCorner = 8,   //!< a corner of the feature skeleton: never moves
};

struct EvolvingMesh {
  HalfedgeMesh mesh;
  std::vector<SurfacePoint> refs;   //!< per vertex: its point on R
  std::vector<Vec3> positions;      //!< per vertex: ref evaluated on R (cache, see I0)
  std::vector<std::uint8_t> flags;  //!< per vertex: VertexFlag bits

  [[nodiscard]] bool has(Index v, VertexFlag f) const { return (flags[v] & f) != 0; }
  //! Appends a vertex at a surface point of R; returns its index.
  Index add_vertex(const ReferenceMesh& reference, const SurfacePoint& p, std::uint8_t vertex_flags = 0) {
    const Index v = mesh.add_vertex();
    refs.push_back(p);
    positions.push_back(reference.point(p));
    flags.push_back(vertex_flags);
    return v;
  }
  //! Recomputes positions from refs (I0).
  void update_positions(const ReferenceMesh& reference) {
    positions.resize(refs.size());
    for (std::size_t v = 0; v < refs.size(); ++v)
      if (refs[v].face != kInvalidIndex) positions[v] = reference.point(refs[v]);
  }
  //! Drops deleted elements, keeping refs, positions and flags in step with the vertices.
  void garbage_collect();
  //! Renumbers vertices (new k = old order[k]), carrying refs, positions and flags along, then
  //! edges and faces in the new vertex order (HalfedgeMesh::renumber_by_vertices), for locality.
  void permute_vertices(const std::vector<Index>& order);
  //! The output triangle mesh (positions + faces).
  [[nodiscard]] TriangleMesh to_triangle_mesh() const;
};

}  // namespace isoremesh
