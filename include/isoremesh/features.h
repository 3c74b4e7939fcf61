//! \file features.h
//! The feature skeleton of a mesh (paper §3.1): crease edges (face normals differing by at least
//! an angle), user-tagged edges and boundary edges, chained into backbones between corners.
#pragma once

#include <cstddef>
#include <vector>

#include "isoremesh/feature_edges.h"
#include "isoremesh/mesh.h"

namespace isoremesh {

struct FeatureDetection {
  double angle_deg = -1.0;         //!< crease threshold in degrees; < 0: only boundary and user edges
  FeatureEdgeList user_edges;      //!< extra feature edges (vertex index pairs)
  double corner_angle_deg = -1.0;  //!< sharp turns of a feature line become corners; < 0: off
};

//! A backbone: vertex indices along a chain of feature edges. Open backbones run from a corner
//! to a corner (possibly the same vertex); closed ones are loops without corners (the last
//! vertex connects back to the first).
struct FeatureLine {
  std::vector<Index> vertices;
  bool closed = false;
};

struct FeatureSkeletonInfo {
  std::vector<FeatureLine> backbones;
  std::vector<Index> corners;  //!< ascending
  std::size_t open_backbones = 0;
  FeatureEdgeList edges;  //!< every feature edge, (a, b) with a < b, sorted
};

//! The skeleton of a valid (manifold, oriented) mesh, in the mesh's own vertex indices.
//! \throw InvalidInput if the mesh is not manifold or a user edge is not an edge.
FeatureSkeletonInfo extract_feature_skeleton(const TriangleMesh& mesh, const FeatureDetection& detection);

//! One-sided distance from the feature edges `from_edges` of `from` to the feature edges
//! `to_edges` of `to`: the largest distance of a point on the first set to the nearest point of
//! the second (each edge sampled densely). +infinity if `to_edges` is empty and `from_edges`
//! is not.
double feature_edge_distance(const TriangleMesh& from, const FeatureEdgeList& from_edges,
                             const TriangleMesh& to, const FeatureEdgeList& to_edges);

}  // namespace isoremesh
