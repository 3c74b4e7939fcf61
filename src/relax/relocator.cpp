// Relocators (ALGORITHM.md §10). Tracing (§10.2): the displacement is the chordal point of the
// ring triangle minus x_v, taken into the start face's plane and given the flattened step's
// length, then traced as a straightest path from v's surface point. Patches (§10.1): see
// relocate_patch.cpp.
#include "relax/relocator.h"

#include "isoremesh/errors.h"
#include "relax/relocate_patch.h"
#include "relax/relocate_trace.h"

namespace isoremesh::relaxation {

namespace {

class TraceRelocator final : public Relocator {
 public:
  explicit TraceRelocator(const ReferenceMesh& reference) : reference_(reference) {}

  [[nodiscard]] Relocation relocate(const RelocationRequest& q) const override {
    Relocation out;
    out.point = q.refs[0];
    // β0·x_v + β1·x_j + β2·x_k − x_v, written without the cancelling x_v terms.
    const Vec3 d =
        q.beta[1] * (q.positions[1] - q.positions[0]) + q.beta[2] * (q.positions[2] - q.positions[0]);
    const TraceResult t = trace_straightest(reference_, q.refs[0], d, q.planar_length);
    switch (t.stop) {
      case TraceStop::completed:
        out.point = t.end;
        out.status = RelocationStatus::moved;
        break;
      case TraceStop::barrier:
        out.hit_barrier = true;
        if (t.traced_length > 0.0) {
          out.point = t.end;
          out.status = RelocationStatus::moved;
        } else {
          out.status = RelocationStatus::blocked;
        }
        break;
      case TraceStop::step_limit:
      case TraceStop::degenerate:
        out.status = RelocationStatus::failed;
        break;
    }
    return out;
  }

 private:
  const ReferenceMesh& reference_;
};

}  // namespace

std::unique_ptr<Relocator> make_relocator(RelocationMethod method, const ReferenceMesh& reference,
                                          const RelocatorOptions& options) {
  switch (method) {
    case RelocationMethod::trace:
      return std::make_unique<TraceRelocator>(reference);
    case RelocationMethod::patch: {
      PatchOptions patch;
      patch.cache_bytes = options.patch_cache_bytes;
      patch.staged = options.staged_patches;
      return make_patch_relocator(reference, patch);
    }
  }
  throw InvalidOptions("relax: unknown relocation method");
}

}  // namespace isoremesh::relaxation
