#include "relax/mesh_bvh.h"

namespace isoremesh::relaxation {

void MeshBvh::update(const EvolvingMesh& e) {
  const HalfedgeMesh& m = e.mesh;
  current_.positions = e.positions;
  current_.faces.clear();
  face_of_triangle_.clear();
  for (Index f = 0; f < m.faces_size(); ++f) {
    if (m.is_deleted_face(f)) continue;
    const auto t = m.face_vertices(f);
    current_.faces.push_back({t[0], t[1], t[2]});
    face_of_triangle_.push_back(f);
  }
  if (bvh_ && face_of_triangle_ == built_faces_) {
    bvh_->refit(current_);
    ++refits_;
    return;
  }
  // Built on this thread: TBB's threads (which a concurrent build would wake) keep spinning
  // after the build and then compete with the relaxation's threads for the cores.
  bvh_.emplace(current_);
  built_faces_ = face_of_triangle_;
  ++builds_;
}

}  // namespace isoremesh::relaxation
