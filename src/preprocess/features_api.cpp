// The public face of feature extraction (include/isoremesh/features.h) and the feature-edge
// distance used to check that a remesh keeps the input's feature lines.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "isoremesh/features.h"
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

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = squared_norm(ab);
  const double t = l2 > 0.0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return distance(p, a + t * ab);
}

// A uniform grid over segments' bounding boxes, for nearest-segment queries.
class SegmentGrid {
 public:
  SegmentGrid(const TriangleMesh& mesh, const FeatureEdgeList& edges) : mesh_(mesh), edges_(edges) {
    Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
            std::numeric_limits<double>::max()};
    Vec3 hi = -lo;
    double total = 0.0;
    for (const auto& e : edges) {
      for (Index v : e)
        for (int c = 0; c < 3; ++c) {
          lo[c] = std::min(lo[c], mesh.positions[v][c]);
          hi[c] = std::max(hi[c], mesh.positions[v][c]);
        }
      total += distance(mesh.positions[e[0]], mesh.positions[e[1]]);
    }
    lo_ = lo;
    cell_ = std::max(total / static_cast<double>(std::max<std::size_t>(edges.size(), 1)),
                     1e-12 * norm(hi - lo) + 1e-300);
    for (int c = 0; c < 3; ++c)
      dims_[c] = std::clamp(static_cast<long>((hi[c] - lo[c]) / cell_) + 1, 1L, 256L);
    for (int c = 0; c < 3; ++c)
      cell_size_[c] = std::max((hi[c] - lo[c]) / static_cast<double>(dims_[c]), cell_ * 1e-9);
    cells_.resize(static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]));
    for (std::size_t k = 0; k < edges.size(); ++k) {
      const Vec3& a = mesh.positions[edges[k][0]];
      const Vec3& b = mesh.positions[edges[k][1]];
      std::array<long, 3> c0{}, c1{};
      for (int c = 0; c < 3; ++c) {
        c0[static_cast<std::size_t>(c)] = cell_of(std::min(a[c], b[c]), c);
        c1[static_cast<std::size_t>(c)] = cell_of(std::max(a[c], b[c]), c);
      }
      for (long x = c0[0]; x <= c1[0]; ++x)
        for (long y = c0[1]; y <= c1[1]; ++y)
          for (long z = c0[2]; z <= c1[2]; ++z) cells_[index(x, y, z)].push_back(static_cast<Index>(k));
    }
  }

  double nearest(const Vec3& p) const {
    // Search growing shells of cells until the best distance is certain.
    std::array<long, 3> c{};
    for (int k = 0; k < 3; ++k) c[static_cast<std::size_t>(k)] = cell_of(p[k], k);
    double best = std::numeric_limits<double>::infinity();
    const double min_size = std::min({cell_size_[0], cell_size_[1], cell_size_[2]});
    const long max_ring = std::max({dims_[0], dims_[1], dims_[2]});
    for (long ring = 0; ring <= max_ring; ++ring) {
      for (long x = c[0] - ring; x <= c[0] + ring; ++x)
        for (long y = c[1] - ring; y <= c[1] + ring; ++y)
          for (long z = c[2] - ring; z <= c[2] + ring; ++z) {
            if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != ring) continue;
            if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) continue;
            for (Index k : cells_[index(x, y, z)])
              best = std::min(best, point_segment_distance(p, mesh_.positions[edges_[k][0]],
                                                           mesh_.positions[edges_[k][1]]));
          }
      // Every point farther than ring cells away is at least ring * min_size away.
      if (best <= static_cast<double>(ring) * min_size) break;
    }
    return best;
  }

 private:
  long cell_of(double x, int c) const {
    return std::clamp(static_cast<long>((x - lo_[c]) / cell_size_[c]), 0L, dims_[c] - 1);
  }
  std::size_t index(long x, long y, long z) const {
    return static_cast<std::size_t>((x * dims_[1] + y) * dims_[2] + z);
  }

  const TriangleMesh& mesh_;
  const FeatureEdgeList& edges_;
  Vec3 lo_;
  double cell_ = 1.0;
  std::array<long, 3> dims_{1, 1, 1};
  std::array<double, 3> cell_size_{1.0, 1.0, 1.0};
  std::vector<std::vector<Index>> cells_;
};

}  // namespace

double feature_edge_distance(const TriangleMesh& from, const FeatureEdgeList& from_edges,
                             const TriangleMesh& to, const FeatureEdgeList& to_edges) {
  if (from_edges.empty()) return 0.0;
  if (to_edges.empty()) return std::numeric_limits<double>::infinity();
  const SegmentGrid grid(to, to_edges);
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
      worst = std::max(worst, grid.nearest((1.0 - t) * a + t * b));
    }
  }
  return worst;
}

}  // namespace isoremesh
