// Relocation of a relaxed vertex onto the reference mesh R (paper §5 "Vertex relocation";
// ALGORITHM.md §10): turns the Lloyd target, given in the flattened ring as a fan triangle of
// the evolving mesh plus barycentric coordinates, into a new surface point on R. The method is
// behind an interface so that the paper's patch parametrisation can be added next to tracing.
#pragma once

#include <array>
#include <memory>

#include "isoremesh/mesh.h"
#include "mesh/reference_mesh.h"

namespace isoremesh {

enum class RelocationMethod {
  trace,  //!< straightest-path tracing over R (ALGORITHM.md §10.2)
  // patch,  //!< patch + mean value parametrisation (§10.1), a later issue
};

namespace relaxation {

//! The Lloyd target of vertex v: the point Σ beta_k corner_k of the evolving triangle
//! (v, w_j, w_{j+1}) (corner 0 is always v), as located in v's flattened 1-ring.
struct RelocationRequest {
  std::array<SurfacePoint, 3> refs;  //!< surface points of v, w_j, w_{j+1}
  std::array<Vec3, 3> positions;     //!< their positions (R.point(refs[k]))
  std::array<double, 3> beta{1, 0, 0};
  double planar_length = 0.0;  //!< |v*|, the step length in the flattened ring
};

enum class RelocationStatus {
  moved,    //!< point is the new surface point (possibly stopped short at a barrier)
  blocked,  //!< a barrier right at the start: v stays
  failed,   //!< the method could not relocate (degenerate data, step limit): v stays
};

struct Relocation {
  SurfacePoint point;
  RelocationStatus status = RelocationStatus::failed;
  bool hit_barrier = false;  //!< the move was cut short at a feature or boundary of R
};

//! A relocation method. relocate() is called concurrently from many threads and must give the
//! same answer for the same request regardless of call order (results must not depend on the
//! thread count).
class Relocator {
 public:
  virtual ~Relocator() = default;
  [[nodiscard]] virtual Relocation relocate(const RelocationRequest& request) const = 0;
};

//! The relocator for the given method over R (which must outlive it).
std::unique_ptr<Relocator> make_relocator(RelocationMethod method, const ReferenceMesh& reference);

}  // namespace relaxation
}  // namespace isoremesh
