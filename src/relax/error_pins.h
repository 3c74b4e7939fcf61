// Error pins (an addition to the paper's relaxation). Uniform Lloyd relaxation places vertices
// by area only. Where R is thinner or sharper than the output edge length (the tips of thin
// blades such as ears), the flattened 1-ring sees the vertices across the blade as near
// neighbours, the cells are pushed away from the rim, and relaxation steadily drifts the
// vertices off the tip: the relaxed mesh cuts the tip off and the input lies far from the
// result. Between Lloyd iterations, the vertices of R farthest from the current evolving mesh
// get a nearby free vertex moved exactly onto them; that vertex is then tethered to its pin (it
// may move only a little, to let the triangles around it relax) while the others relax around it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "mesh/evolving_mesh.h"
#include "mesh/reference_mesh.h"
#include "relax/mesh_bvh.h"
#include "relax/region_walk.h"
#include "relax/worker_pool.h"

namespace isoremesh::relaxation {

struct PinStats {
  std::size_t candidates = 0;  //!< vertices of R farther than the limit from the mesh
  std::size_t pinned = 0;      //!< vertices moved onto one of them and tethered
};

//! One pass. A vertex of R off its boundary and feature lines is a candidate if no triangle of
//! the evolving mesh lies within `ratio` times that triangle's mean edge length of it (tested on
//! the nearest triangle, and first on the one that covered the previous vertex of R and its
//! three neighbours); h is then the nearest triangle's mean edge length. In order of decreasing
//! distance (ties by index), a candidate p farther than h from the pins of this pass gets the
//! nearest of the (at most 6) nearest free, untethered vertices among the nearest triangle's
//! vertices and their neighbours whose fan at p would neither fold against R's normals nor have
//! an angle below `min_angle_deg`. That vertex's surface point becomes p's, and it is tethered:
//! tether[v] = p, tether_r2[v] = (tether_length·h)² (tether_r2 < 0 marks untethered vertices;
//! both arrays have one entry per mesh vertex). Positions are updated; connectivity is not.
//! Deterministic for any thread count: the distances are computed in fixed chunks from the mesh
//! alone, the rest is serial. `index` (optional) keeps E's BVH from one call to the next.
PinStats pin_far_points(EvolvingMesh& mesh, const ReferenceMesh& reference,
                        const std::vector<std::uint8_t>& free, std::vector<Vec3>& tether,
                        std::vector<double>& tether_r2, double ratio, double tether_length,
                        double min_angle_deg, WorkerPool& pool, MeshBvh* index = nullptr);

//! The error one vertex move causes around it. Over the vertices of R near the vertex's fan
//! before and after the move (within the longest spoke of either fan, found by a walk over R
//! from the faces under v and y), worst_increase() returns the largest squared distance to the
//! fan and the triangles around it among those the move takes farther away; 0 if it takes none.
//! Keeps its scratch between calls; not for concurrent use. With `pool` (of two or more threads),
//! a large region is measured in two halves on the pool, with the same result: worst_increase()
//! must then not be called from one of the pool's tasks.
class ErrorProbe {
 public:
  explicit ErrorProbe(const ReferenceMesh& reference, WorkerPool* pool = nullptr);
  //! v moved to y, a point of R on its face y_face.
  double worst_increase(const EvolvingMesh& mesh, Index v, const Vec3& y, Index y_face);

 private:
  // The vertices of R within radius_a of centre_a or radius_b of centre_b, near the two faces.
  const std::vector<Index>& gather(Index start_a, Index start_b, const Vec3& centre_a, double radius_a,
                                   const Vec3& centre_b, double radius_b);

  const ReferenceMesh& r_;
  RegionWalk walk_;
  WorkerPool* pool_;
  std::vector<Index> ring_, rest_;
  std::vector<Vec3> ring_positions_;
};

struct SnapStats {
  std::size_t candidates = 0;  //!< vertices of R farther than the limit from the mesh
  std::size_t tries = 0;       //!< moves that passed the shape guard and had their error measured
  std::size_t undone = 0;      //!< snaps undone by `settle`
  std::size_t snapped = 0;     //!< vertices moved onto one of them
  //! The candidates tried and not snapped, farthest first: (vertex of R, nearest mesh face).
  std::vector<std::array<Index, 2>> failed;
};

//! Error snap, one pass (after the last Lloyd iteration): the candidates are those of
//! pin_far_points(); at most `max_snaps` are snapped, the farthest first (each snap costs some
//! triangle quality, and only the largest errors matter for the Hausdorff distance). Once a
//! candidate fails, only candidates at least 0.9 times as far as the first failed one or within
//! two edge lengths of a failed one are tried, and the pass ends after max(256, 8·max_snaps)
//! measured moves (tries). In order of decreasing
//! distance, a candidate p not within h of a target of this pass gets the first of the (at most 6) nearest
//! free vertices not yet snapped, among the nearest triangle's vertices and their neighbours, such that
//!  - its fan at p neither folds against R's normals nor has an angle below `min_angle_deg`, and
//!  - the largest distance from the vertices of R near its old and its new fan to the fan and
//!    the triangles around it drops below `gain` times its value before the move.
//! That vertex's surface point becomes p's and snapped[v] is set (one entry per mesh vertex).
//! Positions are updated, connectivity is not. Deterministic for any thread count. `index` as for
//! pin_far_points().
//! With `settle`, each move is then handed to settle(v, old surface point, old position), which
//! may move other vertices and returns whether to keep it; if not, it must have restored v and
//! everything it moved, and the next vertex is tried.
SnapStats snap_far_points(EvolvingMesh& mesh, const ReferenceMesh& reference,
                          const std::vector<std::uint8_t>& free, std::vector<std::uint8_t>& snapped,
                          double ratio, std::size_t max_snaps, double min_angle_deg, double gain,
                          const std::function<bool(Index, const SurfacePoint&, const Vec3&)>& settle,
                          WorkerPool& pool, MeshBvh* index = nullptr);

}  // namespace isoremesh::relaxation
