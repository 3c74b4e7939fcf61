// Gap repair (an addition to the paper's relaxation, after the error snap and the polish). The
// error pins and the snap look at the vertices of R far from the result; this step looks the
// other way, at the points of the result far from R: where an output edge or triangle spans a
// notch or a concavity of R narrower than the edge length (Igea's jagged base rim, the rounded
// strip between fandisk's curved creases), its middle lies off R although its vertices lie on it.
// Each such triangle is offered two local changes, the one that brings the result closest to R
// wins: flipping one of its edges to the other diagonal of the quad (even if that is not
// Delaunay), or moving one of its vertices towards the point of R nearest to the far sample
// (onto R, found by a descent over R's faces). A change must keep every triangle it touches
// above an angle floor, must not fold a triangle against R's normals, and must not take a
// vertex of R farther from the result than `gain` times the repaired distance.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/evolving_mesh.h"
#include "mesh/reference_mesh.h"
#include "relax/mesh_bvh.h"
#include "relax/worker_pool.h"

namespace isoremesh::relaxation {

//! The point of R nearest to p found by a descent over R's faces from `start` (to the nearest
//! neighbour across an edge while that is nearer), then a search of every face that meets the
//! ball around p through the point found, reached over edges from it. Exact unless that ball
//! meets R in several pieces (then an upper bound of the distance). With `enough2`, the search
//! stops as soon as it has a point within sqrt(enough2) of p (an upper bound then).
//! Keeps its visit stamps between calls; one instance per thread. On cache lines of its own, so
//! that the instances of different threads, side by side in a vector, do not share one (each
//! call writes the visit counter and the queue).
class alignas(64) SurfaceDescent {
 public:
  explicit SurfaceDescent(const ReferenceMesh& reference);
  struct Result {
    SurfacePoint point;  //!< on R
    Vec3 position;
    double distance2 = 0.0;
  };
  Result nearest(const Vec3& p, Index start, double enough2 = -1.0);

 private:
  const ReferenceMesh& r_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t visit_ = 0;
  std::vector<Index> queue_;
};

struct GapStats {
  std::size_t candidates = 0;   //!< triangles farther than the limit from R
  std::size_t flips = 0;        //!< edges flipped to the other diagonal
  std::size_t moves = 0;        //!< vertices moved towards R
  std::size_t input_flips = 0;  //!< flips for far vertices of R (far_input)
  std::size_t input_moves = 0;  //!< moves for far vertices of R (far_input)
};

//! One pass. A triangle of the mesh is a candidate if its centroid or one of its edge midpoints
//! lies farther from R than `ratio` times its mean edge length. Farthest first (ties by face
//! index), and for at most `max_repairs` triangles, each candidate still far gets the best of
//!  - flipping one of its non-feature interior edges (the two new triangles), or
//!  - moving one of its vertices v with free[v] && !locked[v] by the offset from the far sample
//!    to its nearest point on R, or by that offset divided by v's barycentric weight in the
//!    sample (at most 3 times), projected onto R by SurfaceDescent (v's fan),
//! that lowers the largest sample distance over the triangles it changes below `gain` times its
//! value before and below `gain` times the candidate's distance, keeps their smallest angle at
//! least `min_angle_deg`, folds none of them against R's normals, and takes no vertex of R near
//! them farther from the mesh than `gain` times the candidate's distance. If no change qualifies and
//! nudge_below_deg > 0, a flip whose triangles fall below the floor by less than nudge_below_deg degrees is
//! made if moving one vertex of its quad half or all the way to the centroid of its ring (onto R) then lifts
//! every triangle there above the floor with the same distance and probe bounds. Positions, surface points
//! and connectivity change; the vertex count and topology do not. Deterministic for any thread count.
//! `index` (optional) is the BVH of E kept by the caller's earlier passes (relax/mesh_bvh.h).
GapStats repair_gaps(EvolvingMesh& mesh, const ReferenceMesh& reference,
                     const std::vector<std::uint8_t>& free, const std::vector<std::uint8_t>& locked,
                     double ratio, std::size_t max_repairs, double min_angle_deg, double gain,
                     double nudge_below_deg, const std::vector<std::array<Index, 2>>& far_input,
                     WorkerPool& pool, MeshBvh* index = nullptr);

}  // namespace isoremesh::relaxation
