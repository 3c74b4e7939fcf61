// The vertices of R inside a region around a few starting faces, found by a walk over R's faces
// across edges (no BVH): used by the error snap's and the gap repair's probes, which check that a
// local change takes no nearby input vertex farther from the mesh.
#pragma once

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "mesh/reference_mesh.h"

namespace isoremesh::relaxation {

class RegionWalk {
 public:
  explicit RegionWalk(const ReferenceMesh& reference)
      : r_(reference), face_stamp_(reference.num_faces(), 0), vertex_stamp_(reference.num_vertices(), 0) {}

  //! The vertices q of R with inside(position of q), among the corners of the faces reached from
  //! `starts`: the walk enters a face across an edge if one of its corners is inside. In the
  //! order found; valid until the next call.
  template <class Inside, class Starts>
  const std::vector<Index>& gather(const Starts& starts, const Inside& inside) {
    if (++visit_ == 0) {  // the stamps wrapped around: clear them
      std::fill(face_stamp_.begin(), face_stamp_.end(), 0);
      std::fill(vertex_stamp_.begin(), vertex_stamp_.end(), 0);
      visit_ = 1;
    }
    faces_.clear();
    region_.clear();
    for (const Index f : starts)
      if (face_stamp_[f] != visit_) {
        face_stamp_[f] = visit_;
        faces_.push_back(f);
      }
    for (std::size_t k = 0; k < faces_.size(); ++k) {
      const Index f = faces_[k];
      for (int j = 0; j < 3; ++j) {
        const Index q = r_.faces[f][static_cast<std::size_t>(j)];
        if (vertex_stamp_[q] != visit_) {
          vertex_stamp_[q] = visit_;
          if (inside(r_.positions[q])) region_.push_back(q);
        }
        const Index across = r_.across[face_edge(f, j)];
        if (across == kInvalidIndex) continue;
        const Index g = face_of(across);
        if (face_stamp_[g] == visit_) continue;
        const Triangle& t = r_.faces[g];
        if (inside(r_.positions[t[0]]) || inside(r_.positions[t[1]]) || inside(r_.positions[t[2]])) {
          face_stamp_[g] = visit_;
          faces_.push_back(g);
        }
      }
    }
    return region_;
  }
  template <class Inside>
  const std::vector<Index>& gather(std::initializer_list<Index> starts, const Inside& inside) {
    return gather<Inside, std::initializer_list<Index>>(starts, inside);
  }

 private:
  const ReferenceMesh& r_;
  std::vector<std::uint32_t> face_stamp_, vertex_stamp_;
  std::uint32_t visit_ = 0;
  std::vector<Index> faces_, region_;
};

}  // namespace isoremesh::relaxation
