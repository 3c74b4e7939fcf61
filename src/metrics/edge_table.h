// Internal to the metrics stage: face classification and the sorted table of edge incidences
// from which topology and valences are read. Works on any index soup, never throws.
#pragma once

#include <cstdint>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh::metrics {

enum class FaceKind : std::uint8_t { kValid, kRepeatedIndex, kInvalidIndex };

inline FaceKind classify_face(const Triangle& t, std::size_t num_vertices) {
  if (t[0] >= num_vertices || t[1] >= num_vertices || t[2] >= num_vertices) return FaceKind::kInvalidIndex;
  if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) return FaceKind::kRepeatedIndex;
  return FaceKind::kValid;
}

//! One side of face `face`: the edge from corner `corner` to corner (corner + 1) % 3.
struct EdgeIncidence {
  std::uint64_t key;  //!< (min vertex << 32) | max vertex
  Index face;
  std::uint8_t corner;
  bool forward;  //!< the face runs from the smaller to the larger vertex

  [[nodiscard]] Index low() const { return static_cast<Index>(key >> 32U); }
  [[nodiscard]] Index high() const { return static_cast<Index>(key & 0xffffffffULL); }
};

//! Incidences of all kValid faces, sorted by key, then face, then corner, so that the faces of
//! one edge are consecutive and the order does not depend on anything but the input.
std::vector<EdgeIncidence> sorted_edge_incidences(const TriangleMesh& mesh);

}  // namespace isoremesh::metrics
