//! \file metrics.h
//! Quality and error metrics of Table 1 (Fuhrmann et al. 2010): triangle angles, valences,
//! topology, and the Metro-style two-sided Hausdorff distance [Cignoni, Rocchini, Scopigno 98].
//! Every function here reports on whatever mesh it is given (broken meshes too) and never throws
//! on bad geometry or connectivity.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "isoremesh/mesh.h"
#include "isoremesh/vec3.h"

namespace isoremesh {

// --- topology -----------------------------------------------------------------------------------

//! Combinatorial summary of a triangle mesh.
//!
//! Faces are classified first: a face with an index >= #V is *invalid* and ignored everywhere;
//! a face with a repeated index is *degenerate* and takes part in components and vertex fans but
//! has no edges. Edges are the distinct unordered vertex pairs of the remaining faces.
//! A component is a maximal set of faces connected through shared vertices; a boundary loop is a
//! connected component of the graph of boundary edges (edges with exactly one face), which for a
//! manifold mesh is one boundary cycle. Per component, chi = V - E + F and
//! genus = (2 - chi - b) / 2; genus is defined (>= 0) only for edge- and vertex-manifold,
//! orientable meshes without repeated-index faces, otherwise -1.
struct Topology {
  std::size_t vertices = 0;  //!< #V, unreferenced vertices included
  std::size_t faces = 0;     //!< #F, every face of the input
  std::size_t edges = 0;     //!< distinct undirected edges
  std::size_t components = 0;
  std::size_t boundary_loops = 0;
  bool edge_manifold = true;              //!< no edge with more than two faces
  bool vertex_manifold = true;            //!< the faces around every vertex form one fan
  bool oriented = true;                   //!< every two-face edge is traversed once each way
  bool orientable = true;                 //!< some choice of face orientations would be oriented
  long euler_characteristic = 0;          //!< referenced vertices - edges + faces with 3 distinct indices
  long genus = 0;                         //!< sum over components; -1 if undefined
  std::size_t degenerate_faces = 0;       //!< repeated index or zero area (relative to edge length)
  std::size_t duplicate_faces = 0;        //!< extra copies of a face's vertex set (any orientation)
  std::size_t unreferenced_vertices = 0;  //!< vertices no valid face uses
  std::size_t referenced_vertices = 0;
  std::size_t invalid_faces = 0;          //!< faces with an out-of-range vertex index
  std::size_t repeated_index_faces = 0;   //!< faces such as (a, a, b); counted in degenerate_faces
  std::size_t nonfinite_vertices = 0;     //!< referenced vertices with a NaN or infinite coordinate
  std::size_t boundary_edges = 0;         //!< edges with exactly one face
  std::size_t non_manifold_edges = 0;     //!< edges with more than two faces
  std::size_t non_manifold_vertices = 0;  //!< vertices whose faces form more than one fan
  std::size_t inconsistent_edges = 0;     //!< two-face edges traversed twice in the same direction
  // Per component, in order of each component's first face.
  std::vector<long> component_genus;  //!< -1 where undefined
  std::vector<std::size_t> component_boundary_loops;
  std::vector<long> component_euler_characteristic;
  std::vector<std::size_t> component_faces;
  std::vector<std::size_t> component_vertices;
};

//! Topology of `mesh`. O(n log n); never throws on broken meshes (it may throw std::bad_alloc).
Topology compute_topology(const TriangleMesh& mesh);

//! True if both meshes have the same number of components, boundary loops and Euler
//! characteristic, and the same multiset of per-component (genus, boundary loops) pairs.
bool same_topology(const Topology& a, const Topology& b);

// --- angles and valences ----------------------------------------------------------------------

//! Triangle-quality statistics. Angles are measured with atan2(|a x b|, a . b); faces with an
//! invalid index or a non-finite corner are skipped. Undefined values (no measured face) are NaN.
struct AngleStats {
  double min_angle_deg = 0.0;       //!< Table 1's "Min∠": min over triangles of the smallest angle
  double max_angle_deg = 0.0;       //!< largest angle of any triangle
  double avg_min_angle_deg = 0.0;   //!< Table 1's "Avg∠": unweighted mean of each triangle's min angle
  double share_min_below_30 = 0.0;  //!< fraction (0..1) of triangles whose min angle is < 30°
  double share_min_below_10 = 0.0;  //!< fraction (0..1) of triangles whose min angle is < 10°
  std::map<int, std::size_t> valence_histogram;  //!< valence -> number of referenced vertices
  double share_valence_6 = 0.0;                  //!< fraction of referenced vertices with valence 6
  std::size_t measured_faces = 0;
  std::size_t skipped_faces = 0;
};

AngleStats compute_angle_stats(const TriangleMesh& mesh);

//! The three interior angles (radians) of triangle (a, b, c), at a, b and c. A zero-length side
//! gives 0 at the corners it touches.
std::array<double, 3> triangle_angles(const Vec3& a, const Vec3& b, const Vec3& c);

// --- surface distance -------------------------------------------------------------------------

struct DistanceOptions {
  //! Face samples per side = factor * max(|F1|, |F2|), Metro's default with factor 10. Each side
  //! is additionally sampled on all its vertices and with 1/10 as many samples on its edges.
  double samples_per_face_factor = 10.0;
  std::uint64_t seed = 1;  //!< drives the random placement of samples on faces too small for one
  int threads = 0;         //!< 0 = all cores; results do not depend on it
};

//! Two-sided distance between two surfaces, Metro-style: each mesh is sampled on vertices, edges
//! and faces ("similar triangles" subdivision of each face, samples distributed by area) and each
//! sample's exact distance to the other mesh is found through a BVH.
//!
//! `diagonal` is the REFERENCE's bounding-box diagonal and `relative_hausdorff` divides by it.
//! Metro and Table 1 divide instead by the diagonal of the union of both bounding boxes enlarged
//! by 2% of its diagonal on every side: that is `metro_diagonal` / `metro_relative_hausdorff`.
struct DistanceStats {
  double hausdorff = 0.0;     //!< max(forward_max, backward_max)
  double forward_max = 0.0;   //!< max over samples of `mesh` of the distance to `reference`
  double backward_max = 0.0;  //!< max over samples of `reference` of the distance to `mesh`
  double mean = 0.0;          //!< (forward_mean + backward_mean) / 2
  double rms = 0.0;           //!< sqrt((forward_rms^2 + backward_rms^2) / 2)
  double forward_mean = 0.0;  //!< area-weighted mean over the face samples of `mesh`
  double backward_mean = 0.0;
  double forward_rms = 0.0;
  double backward_rms = 0.0;
  double diagonal = 0.0;                  //!< reference bbox diagonal
  double relative_hausdorff = 0.0;        //!< hausdorff / diagonal
  double metro_diagonal = 0.0;            //!< diagonal of the 2%-enlarged union box (Metro)
  double metro_relative_hausdorff = 0.0;  //!< hausdorff / metro_diagonal (Table 1's "Error")
  std::size_t forward_samples = 0;        //!< samples taken on `mesh`
  std::size_t backward_samples = 0;       //!< samples taken on `reference`
};

//! Distance between `mesh` and `reference`. If exactly one mesh has no usable face the distances
//! are +infinity; if neither has, they are 0. Deterministic for any thread count.
DistanceStats surface_distance(const TriangleMesh& mesh, const TriangleMesh& reference,
                               const DistanceOptions& options = {});

//! Exact closest point on triangle (a, b, c) to p [Ericson, Real-Time Collision Detection, 5.1.5];
//! degenerate triangles are handled as their longest side.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

//! Bounding-volume hierarchy over a mesh's triangles for exact closest-point queries. Faces with
//! an invalid index or a non-finite corner are left out. The mesh is copied; the BVH does not
//! refer to it afterwards. Queries are const and may run concurrently. A moved-from BVH may only
//! be destroyed or assigned to.
class TriangleBvh {
 public:
  struct Hit {
    double distance = 0.0;  //!< +infinity if the BVH is empty
    Index face = kInvalidIndex;
    Vec3 point;
  };

  //! threads: how many threads may build it (0: all cores); the tree is the same for any number.
  explicit TriangleBvh(const TriangleMesh& mesh, int threads = 1);
  ~TriangleBvh();
  TriangleBvh(TriangleBvh&&) noexcept;
  TriangleBvh& operator=(TriangleBvh&&) noexcept;
  TriangleBvh(const TriangleBvh&) = delete;
  TriangleBvh& operator=(const TriangleBvh&) = delete;

  //! Moves the BVH to the corners of `mesh`, which must have as many faces as the mesh it was
  //! built from, each face usable (valid indices, finite corners) if and only if it was then;
  //! the corners may have moved and the faces may have other vertices (edge flips). The tree is
  //! kept and its boxes recomputed: queries stay exact, at a cost that grows the farther the
  //! triangles moved. Much cheaper than a new build. Throws std::invalid_argument if the faces do
  //! not match.
  void refit(const TriangleMesh& mesh);

  //! Closest point of the surface to p.
  [[nodiscard]] Hit closest(const Vec3& p) const;
  //! Same, but starts from face `hint` (e.g. the previous query's face), which speeds up
  //! coherent queries. The distance does not depend on the hint (only which face is reported
  //! when several are equally close); an out-of-range hint is ignored.
  [[nodiscard]] Hit closest(const Vec3& p, Index hint) const;
  //! Closest point within `max_distance` of p; face == kInvalidIndex if there is none.
  [[nodiscard]] Hit closest_within(const Vec3& p, double max_distance) const;

  [[nodiscard]] bool empty() const;
  [[nodiscard]] std::size_t num_triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace isoremesh
