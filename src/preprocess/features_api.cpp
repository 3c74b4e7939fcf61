// The public face of feature extraction (include/isoremesh/features.h) and the feature-edge
// distance used to check that a remesh keeps the input's feature lines.
#include <algorithm>
#include <limits>

#include "isoremesh/features.h"
#include "isoremesh/metrics.h"
#include "preprocess/features.h"

namespace isoremesh {

FeatureSkeletonInfo extract_feature_skeleton(const TriangleMesh& mesh, const FeatureDetection& detection) {
  ReferenceMesh r = ReferenceMesh::build(mesh);
  FeatureOptions options;
  options.angle_deg = detection.angle_deg;
  options.user_edges = detection.user_edges;
  options.corner_angle_deg = detection.corner_angle_deg;
  tag_feature_edges(r, options, "mesh");
  const FeatureSkeleton skeleton = build_skeleton(r, detection.corner_angle_deg);
  FeatureSkeletonInfo info;
  info.corners = skeleton.corners;
  info.open_backbones = skeleton.open_backbones;
  for (const Backbone& b : skeleton.backbones) {
    info.backbones.push_back({b.vertices, b.closed});
    for (std::size_t k = 0; k < b.edges.size(); ++k) {
      const Index u = b.vertices[k], w = b.vertices[(k + 1) % b.vertices.size()];
      info.edges.push_back({std::min(u, w), std::max(u, w)});
    }
  }
  std::sort(info.edges.begin(), info.edges.end());
  return info;
}

namespace {

// The edges as zero-area triangles (a, b, copy of b) in a TriangleBvh: its distance to such a
// triangle is the distance to the segment ab. Memory proportional to the edges, and a query
// descends the tree (a uniform grid needed up to 256³ cells and searched shells of empty cells
// when the nearest edge was far).
TriangleBvh segment_bvh(const TriangleMesh& mesh, const FeatureEdgeList& edges) {
  TriangleMesh segments;
  segments.positions.reserve(3 * edges.size());
  segments.faces.reserve(edges.size());
  for (const auto& e : edges) {
    const auto k = static_cast<Index>(segments.positions.size());
    segments.positions.push_back(mesh.positions[e[0]]);
    segments.positions.push_back(mesh.positions[e[1]]);
    segments.positions.push_back(mesh.positions[e[1]]);
    segments.faces.push_back({k, k + 1, k + 2});
  }
  return TriangleBvh(segments);
}

}  // namespace

double feature_edge_distance(const TriangleMesh& from, const FeatureEdgeList& from_edges,
                             const TriangleMesh& to, const FeatureEdgeList& to_edges) {
  if (from_edges.empty()) return 0.0;
  if (to_edges.empty()) return std::numeric_limits<double>::infinity();
  const TriangleBvh segments = segment_bvh(to, to_edges);
  double mean_length = 0.0;
  for (const auto& e : to_edges) mean_length += distance(to.positions[e[0]], to.positions[e[1]]);
  mean_length /= static_cast<double>(to_edges.size());
  double worst = 0.0;
  for (const auto& e : from_edges) {
    const Vec3& a = from.positions[e[0]];
    const Vec3& b = from.positions[e[1]];
    // Samples no farther apart than a tenth of the target's mean edge length.
    const int n = std::clamp(static_cast<int>(10.0 * distance(a, b) / mean_length) + 1, 2, 1000);
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      worst = std::max(worst, segments.closest((1.0 - t) * a + t * b).distance);
    }
  }
  return worst;
}

}  // namespace isoremesh
