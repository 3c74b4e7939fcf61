// The edge-incidence table shared by the topology and valence metrics: every side of every
// valid face, sorted so that an edge's faces are adjacent (O(n log n), no hashing).
#include "metrics/edge_table.h"

#include <algorithm>

namespace isoremesh::metrics {

std::vector<EdgeIncidence> sorted_edge_incidences(const TriangleMesh& mesh) {
  std::vector<EdgeIncidence> table;
  table.reserve(3 * mesh.faces.size());
  const std::size_t nv = mesh.positions.size();
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Triangle& t = mesh.faces[f];
    if (classify_face(t, nv) != FaceKind::kValid) continue;
    for (std::uint8_t i = 0; i < 3; ++i) {
      const Index a = t[i];
      const Index b = t[(i + 1) % 3];
      const Index lo = std::min(a, b);
      const Index hi = std::max(a, b);
      table.push_back({(std::uint64_t{lo} << 32U) | hi, static_cast<Index>(f), i, a < b});
    }
  }
  // The table is generated in (face, corner) order, so a stable sort by key gives the order by
  // (key, face, corner): a counting sort by the low vertex, then a stable sort of each (small)
  // bucket by the high vertex. Linear for bounded valences, unlike a comparison sort of it all.
  std::vector<std::size_t> start(nv + 1, 0);
  for (const EdgeIncidence& e : table) ++start[e.low() + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<EdgeIncidence> sorted(table.size());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (const EdgeIncidence& e : table) sorted[fill[e.low()]++] = e;
  }
  auto by_key = [](const EdgeIncidence& x, const EdgeIncidence& y) { return x.key < y.key; };
  for (std::size_t v = 0; v < nv; ++v) {
    const auto first = sorted.begin() + static_cast<std::ptrdiff_t>(start[v]);
    const auto last = sorted.begin() + static_cast<std::ptrdiff_t>(start[v + 1]);
    if (last - first > 32) {
      std::stable_sort(first, last, by_key);
      continue;
    }
    for (auto i = first; i != last; ++i)
      for (auto j = i; j != first && by_key(*j, *(j - 1)); --j) std::iter_swap(j, j - 1);
  }
  return sorted;
}

}  // namespace isoremesh::metrics
