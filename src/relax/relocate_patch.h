// Vertex relocation through parametrised patches of the reference mesh (paper §5 "Vertex
// relocation" after Surazhsky & Gotsman [SG03]; ALGORITHM.md §10.1): a roundish patch gathered by
// breadth-first search, flattened by Floater's mean value coordinates onto the unit disk, the
// target mapped by its barycentric coordinates and located in the parameter domain.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "isoremesh/mesh.h"
#include "mesh/reference_mesh.h"
#include "relax/patch_cache.h"
#include "relax/relocator.h"
#include "relax/ring_flattening.h"

namespace isoremesh::relaxation {

struct PatchOptions {
  std::size_t cache_bytes = std::size_t{256} << 20;  //!< cleanup threshold of the patch cache (paper: 256 MB)
  double evict_fraction = 0.2;  //!< share of the patches dropped per cleanup (paper: 20%)
  //! Rings of faces added around the union of the three searches, so that the target, which
  //! may leave the hull of the three faces, and the neighbours' targets are covered.
  int margin_rings = 2;
  //! Also add as many rings as the deepest of the three searches needed, which makes the patch
  //! about twice as wide as the target triangle, so the next vertices in first-appearance order
  //! find it in the cache.
  bool margin_grows_with_depth = true;
  //! Largest patch in faces. The margin also stops at half of the faces of a connected component
  //! of R, so a small closed component is never swallowed whole.
  Index max_faces = 20000;
  //! Feature edges bound the patches (the searches do not cross them, so they lie on the boundary
  //! circle), instead of lying inside them as edges the located segment may not cross.
  bool cut_at_features = false;
  //! A cached patch is reused only if the three surface points of the request map within this
  //! radius of the centre of the unit disk (or within the radius of the request the patch was
  //! built for, which near a feature can be larger): the mean value map is most distorted near
  //! the fixed circular boundary. 1 accepts any patch that covers the faces.
  double reuse_radius = 0.5;
  //! New patches reach the cache only at Relocator::publish() (PatchCache::stage), so that the
  //! results do not depend on the order of concurrent calls; false: at once (the paper).
  bool staged = false;
  //! Staged: relocations per publication in a parallel pass (Relocator::publish_interval).
  std::size_t publish_interval = 128;
};

//! A parametrised disk of R. Local face t is reference face reference_faces()[t], with its
//! corners in R's order. The patch is cut along feature and boundary edges of R (the search
//! never crosses them), so they lie on the boundary circle; a reference vertex whose faces in the
//! patch form several fans (e.g. at the end of a feature line) has one local vertex per fan.
class Patch final : public CachedPatch {
 public:
  //! Marks in `across` for an edge on the patch boundary: a feature or boundary edge of R (a
  //! barrier the target may not cross), or the rim where the patch simply ends.
  static constexpr Index kBarrier = kInvalidIndex - 1;
  static constexpr Index kRim = kInvalidIndex;

  std::vector<std::array<Index, 3>> corners;  //!< local vertex of each corner of each local face
  std::vector<std::array<Index, 3>>
      across;                   //!< 3s+j of the local face edge across edge i, or kBarrier / kRim
  std::vector<Index> vertices;  //!< reference vertex of each local vertex
  std::vector<Vec2> uv;         //!< parameter point of each local vertex (unit disk)
  std::vector<Index> boundary;  //!< the boundary loop, counter-clockwise on the unit circle
  //! Bit i: local edge i is a feature edge of R inside the patch (only without cut_at_features).
  std::vector<std::uint8_t> feature_edges;
  bool interior_features = false;
  //! The largest |u(r)| of the surface points the patch was built for.
  double own_radius = 0.0;

  [[nodiscard]] Index num_faces() const { return static_cast<Index>(corners.size()); }
  //! Parameter point of barycentric coordinates b in local face t.
  [[nodiscard]] Vec2 parameter_point(Index t, const std::array<double, 3>& b) const {
    const auto& c = corners[t];
    return b[0] * uv[c[0]] + b[1] * uv[c[1]] + b[2] * uv[c[2]];
  }

 private:
  friend class PatchBuilder;
  void finish(std::vector<Index> faces);  // sets the cache's face list and the memory charge
};

enum class PatchStatus {
  ok,
  unreachable,  //!< a target cannot be reached without crossing a feature or boundary edge of R
  too_large,    //!< a target is farther than max_faces faces of searching
  not_a_disk,   //!< the faces do not form a topological disk (closed, annulus, several pieces)
  degenerate,   //!< zero-length edges or straight angles: the mean value weights are undefined
  folded,       //!< the parametrisation flipped a triangle (numerically)
};

//! The same point of R expressed in every face that contains it: the face itself, plus the
//! neighbour across the edge when one coordinate is zero, or every face around the vertex when
//! two are. The first entry is the point itself.
std::vector<SurfacePoint> surface_point_aliases(const ReferenceMesh& reference, const SurfacePoint& p);
//! The same, into `out` (its storage is reused).
void surface_point_aliases(const ReferenceMesh& reference, const SurfacePoint& p,
                           std::vector<SurfacePoint>& out);

//! Gathers and parametrises patches of one reference mesh (which must outlive it). build() may be
//! called from several threads at once.
class PatchBuilder {
 public:
  PatchBuilder(const ReferenceMesh& reference, const PatchOptions& options);

  struct Result {
    std::shared_ptr<Patch> patch;  //!< not shared yet: the caller may still set own_radius
    PatchStatus status = PatchStatus::too_large;
  };
  //! A patch that covers face `start` and one alias of each of the `targets` (each a list as
  //! given by surface_point_aliases): breadth-first searches over faces sharing a vertex, from the
  //! start until every target has been seen, then from each target's face found, united and grown
  //! by the margin. If that is not a disk it is retried without the margin, then with the first
  //! search alone.
  [[nodiscard]] Result build(Index start, std::span<const std::span<const SurfacePoint>> targets) const;

  [[nodiscard]] const PatchOptions& options() const { return options_; }

 private:
  Result assemble(std::vector<Index> faces) const;

  const ReferenceMesh& reference_;
  PatchOptions options_;
  std::vector<Index> component_faces_;  // per face: the number of faces of its edge-connected component
};

//! Where a target lands in a patch.
struct PatchLocation {
  enum class Kind {
    inside,   //!< the target lies in local face `face`
    barrier,  //!< the target lies beyond a feature/boundary edge; `face`, `bary` are where the straight
              //!< parameter-space segment from the start reaches it, stepped back inside
    outside,  //!< the target lies beyond the rim: the patch is too small
    failed,   //!< numerical trouble (walk did not terminate, no face contains the target)
  };
  Kind kind = Kind::failed;
  Index face = kInvalidIndex;  //!< local face
  std::array<double, 3> bary{1, 0, 0};
  bool moved = false;  //!< (barrier) the segment left its start before reaching the barrier
};

//! Locates parameter point `target` in the patch by a stochastic visibility walk from local face
//! `start`; where it leaves the (convex) domain, or if feature edges lie inside the patch, follows
//! the segment from `from` (barycentric in `start`) instead, which stops at the first feature edge
//! or boundary edge it crosses. `seed` makes the walk's choices reproducible.
PatchLocation locate_in_patch(const Patch& patch, Index start, const std::array<double, 3>& from, Vec2 target,
                              std::uint64_t seed);

//! The paper's relocator: for the target triangle with refs (r_i, r_j, r_k) find or build a patch
//! containing their faces, map u* = Σ β_k u(r_k) and locate it. Thread-safe; the patch cache is
//! shared, so the result can depend on which patch was cached. Unstaged, that is the order of
//! the calls (deterministic for a fixed call sequence, e.g. one thread); staged, only the patches
//! published before the call.
std::unique_ptr<Relocator> make_patch_relocator(const ReferenceMesh& reference, const PatchOptions& options);

}  // namespace isoremesh::relaxation
