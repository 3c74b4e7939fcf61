// The edge-incidence table shared by the topology and valence metrics: every side of every
// valid face, sorted so that an edge's faces are adjacent (O(n log n), no hashing).
#include "metrics/edge_table.h"

#include <algorithm>

#include "mesh/edge_sort.h"

namespace isoremesh::metrics {

std::vector<EdgeIncidence> sorted_edge_incidences(const TriangleMesh& mesh) {
  const std::size_t nv = mesh.positions.size();
  // Generated in (face, corner) order, so a stable sort by key gives the order by (key, face,
  // corner).
  return sorted_edge_records<EdgeIncidence>(
      nv,
      [&](const auto& emit) {
        for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
          const Triangle& t = mesh.faces[f];
          if (classify_face(t, nv) != FaceKind::kValid) continue;
          for (std::uint8_t i = 0; i < 3; ++i) {
            const Index a = t[i];
            const Index b = t[(i + 1) % 3];
            const Index lo = std::min(a, b);
            const Index hi = std::max(a, b);
            emit(EdgeIncidence{(std::uint64_t{lo} << 32U) | hi, static_cast<Index>(f), i, a < b});
          }
        }
      },
      [](const EdgeIncidence& e) { return e.key; });
}

}  // namespace isoremesh::metrics
