// Relocation of a relaxed vertex onto the reference mesh R (paper §5 "Vertex relocation";
// ALGORITHM.md §10): turns the Lloyd target, given in the flattened ring as a fan triangle of
// the evolving mesh plus barycentric coordinates, into a new surface point on R. Tracing and the
// paper's patch parametrisation are both behind this interface.
#pragma once

#include <array>
#include <cstddef>
#include <memory>

#include "isoremesh/mesh.h"
#include "isoremesh/remesh.h"  // RelocationMethod: trace (§10.2) or patch (§10.1)
#include "mesh/reference_mesh.h"

namespace isoremesh {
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

//! Counters of a relocator with a patch cache (all zero for tracing).
struct RelocatorStats {
  std::size_t cache_hits = 0;        //!< relocations served by a cached patch
  std::size_t cache_misses = 0;      //!< patches built (a lookup failed, or a cached patch was too small)
  std::size_t cache_evictions = 0;   //!< patches dropped by memory cleanups
  std::size_t cache_patches = 0;     //!< patches held now
  std::size_t cache_bytes = 0;       //!< memory held by the cache now
  std::size_t cache_peak_bytes = 0;  //!< the most memory the cache held
  std::size_t patch_failures = 0;    //!< patches that could not be built (not a disk, degenerate, ...)
};

struct RelocatorOptions {
  std::size_t patch_cache_bytes = std::size_t{256} << 20;  //!< patch cache cleanup threshold (paper: 256 MB)
  //! Patches: the cache takes new patches only at publish(), so that a relocation depends on the
  //! request and on what was published, not on the order of concurrent calls (the result does
  //! not depend on the thread count). false: the paper's cache, shared at once; then the result
  //! depends on the call order.
  bool staged_patches = true;
};

//! A relocation method. relocate() is called concurrently from many threads. Tracing gives the
//! same answer for the same request regardless of call order. The patch method's answer depends
//! on which patch its cache returns: with RelocatorOptions::staged_patches only on the patches
//! published before the call, else on the call sequence (reproducible with one thread).
class Relocator {
 public:
  virtual ~Relocator() = default;
  [[nodiscard]] virtual Relocation relocate(const RelocationRequest& request) const = 0;
  //! Makes what the relocate() calls since the last publish() built (patches) available to the
  //! calls after it. Call it between parallel passes, when no relocate() runs.
  virtual void publish() {}
  //! The relocations on this thread until its next begin_batch() form a batch, run in order by
  //! one thread (a fixed share of a pass, whatever the thread count): besides what was
  //! published, they may reuse what the batch built itself. Without it they reuse only what was
  //! published.
  virtual void begin_batch() const {}
  //! How many relocations a parallel pass should run between two publish() calls (a fixed
  //! number, not one per thread, so that results do not depend on the thread count); 0: no need.
  [[nodiscard]] virtual std::size_t publish_interval() const { return 0; }
  //! A snapshot of the counters; safe to call while relocate() runs elsewhere.
  [[nodiscard]] virtual RelocatorStats stats() const { return {}; }
};

//! The relocator for the given method over R (which must outlive it).
std::unique_ptr<Relocator> make_relocator(RelocationMethod method, const ReferenceMesh& reference,
                                          const RelocatorOptions& options = {});

}  // namespace relaxation
}  // namespace isoremesh
