// The live triangles of E with a BVH over them, for the distances from R's vertices that the
// error pins, the error snap and the gap repair measure several times per relaxation. Kept
// between passes: while E's live faces stay the same (flips keep them), the BVH is refitted to
// the new corners instead of built again, which costs a fraction of a build.
#pragma once

#include <optional>
#include <vector>

#include "isoremesh/metrics.h"
#include "mesh/evolving_mesh.h"

namespace isoremesh::relaxation {

class MeshBvh {
 public:
  //! Takes E's current live triangles (in face order) and updates the BVH to them.
  void update(const EvolvingMesh& e);

  //! The triangles of the last update(); triangle k is E's face face_of_triangle()[k].
  [[nodiscard]] const TriangleMesh& triangles() const { return current_; }
  [[nodiscard]] const std::vector<Index>& face_of_triangle() const { return face_of_triangle_; }
  //! Requires an update() with at least one triangle.
  [[nodiscard]] const TriangleBvh& bvh() const { return *bvh_; }
  //! How often update() refitted and built the BVH.
  [[nodiscard]] std::size_t refits() const { return refits_; }
  [[nodiscard]] std::size_t builds() const { return builds_; }

 private:
  TriangleMesh current_;
  std::vector<Index> face_of_triangle_;
  std::vector<Index> built_faces_;  // face_of_triangle_ when the BVH was built
  std::optional<TriangleBvh> bvh_;
  std::size_t refits_ = 0, builds_ = 0;
};

}  // namespace isoremesh::relaxation
