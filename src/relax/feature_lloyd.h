// Relaxation of the feature vertices along the skeleton of R (issue 3.5; ALGORITHM.md §9). The
// paper keeps skeleton samples where resampling put them; this optional step moves each crease or
// boundary sample along its input backbone polyline, so that it stays exactly on that polyline,
// never passes a neighbouring sample and never reaches a corner.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/evolving_mesh.h"
#include "mesh/reference_mesh.h"
#include "relax/ring_flattening.h"
#include "relax/voronoi_cell.h"
#include "relax/worker_pool.h"

namespace isoremesh::relaxation {

//! The same choices as isoremesh::FeatureRelaxation (remesh.h).
enum class FeatureRelaxation {
  //! Feature vertices stay where resampling put them (the paper).
  frozen,
  //! 1D Lloyd on the backbone: each sample moves to the weighted centroid of its 1D Voronoi cell
  //! (the arc between the midpoints to its two neighbours along the backbone). Weight d^(3e/4)
  //! for the CVT exponent e, so that the 1D point density follows √d like the feature sampling
  //! (ALGORITHM.md §5, §7; a 1D CVT has point density ∝ weight^(1/3)).
  line,
  //! Constrained CVT: each interior crease sample moves along the backbone by the tangential
  //! component of the centroid of its surface Voronoi cell (in its flattened 1-ring, both sides
  //! of the crease), which lowers the surface CVT energy under the constraint of staying on the
  //! crease. Boundary samples, whose ring is open, use the line step.
  surface,
};

struct FeatureStepOptions {
  //! Step factor; the target is clamped to the sample's 1D cell. The surface step is damped:
  //! fandisk → 4000 (seeds 1–3, min angle) 28.6 / 27.2 / 32.6° at 0.5, 27.7 / 25.9 / 32.6° at 1.0,
  //! 25.4° (seed 1) at 1.5, against 23.2 / 19.7 / 23.2° frozen.
  double omega = 0.5;
  //! Step factor of the line step (over-relaxation as for surface vertices; 1D Lloyd converges
  //! slowly along long backbones).
  double line_omega = 1.8;
  double density_exponent = 2.0;  //!< the surface CVT exponent e (the weight along lines is d^(3e/4))
  double sliver_sin2 = 0.0;       //!< refuse moves that make a fan triangle thinner than this (sin²)
};

//! Where each movable feature vertex of E sits on the skeleton of R, and the Gauss–Seidel step
//! over them. Built once before the Lloyd iterations (connectivity changes by flips keep feature
//! edges, so a vertex's neighbours along its backbone do not change).
class FeatureRelaxer {
 public:
  //! `kink_barrier_deg` > 0: interior backbone vertices of R whose line turns by more than this
  //! are barriers (a narrow V tip left as a line vertex): a sample does not move past one, and
  //! the samples next to it take the line step over their cell cut at the kink (a free end, whose
  //! 1D equilibrium is half a spacing from it), so that the two sides close in symmetrically
  //! instead of one sample being pulled onto the tip.
  FeatureRelaxer(const EvolvingMesh& e, const ReferenceMesh& r, FeatureRelaxation mode,
                 double kink_barrier_deg = 0.0);

  //! Feature vertices that can move (non-corner samples with two feature neighbours on the
  //! same backbone).
  [[nodiscard]] std::size_t movable() const { return vertices_.size(); }

  //! One sweep over the movable vertices: Gauss–Seidel over colour classes of the movers (no two
  //! neighbours in E share a class, so a class can run in parallel on `pool`, and the result
  //! does not depend on the thread count; without a pool the classes run serially). Appends
  //! the vertices that moved to `moved`, in class order.
  //! The colour classes are kept from one step to the next: call connectivity_changed() after
  //! anything changed E's connectivity (flips).
  void step(EvolvingMesh& e, const FeatureStepOptions& options, std::vector<Index>& moved,
            WorkerPool* pool = nullptr);
  void connectivity_changed() { colours_valid_ = false; }

  //! Arc-length position of vertex v on its backbone (for tests); negative if v is not movable.
  [[nodiscard]] double arc_position(Index v) const;

 private:
  struct Line {
    std::vector<double> length;         // cumulative arc length at each backbone vertex (and the end)
    std::vector<std::uint8_t> forward;  // edges[k] runs from vertices[k] to vertices[k+1]
    double total = 0.0;
    bool closed = false;
    std::vector<double> kinks;  // arc positions of the barrier kinks, ascending
  };
  struct Mover {
    Index vertex = kInvalidIndex;
    Index before = kInvalidIndex;  // the neighbour at the smaller arc position
    Index after = kInvalidIndex;
    std::uint32_t backbone = 0;
    double s = 0.0;         // in [0, total)
    double s_before = 0.0;  // a fixed neighbour's position (unused when it is a mover itself)
    double s_after = 0.0;
    bool on_boundary = false;
  };

  [[nodiscard]] double neighbour_position(const Mover& m, bool before) const;
  [[nodiscard]] SurfacePoint point_at(std::uint32_t backbone, double s) const;
  [[nodiscard]] double density_at(std::uint32_t backbone, double s) const;
  [[nodiscard]] double line_centroid(const Mover& m, double lo, double hi, double exponent,
                                     std::vector<double>& cuts) const;
  // A mover's step, made and not yet stored.
  struct Move {
    std::size_t slot = 0;
    double s = 0.0;
    SurfacePoint ref;
    Vec3 position;
  };
  // Per-thread scratch of the surface step (and of line_centroid).
  struct alignas(64) Scratch {
    std::vector<Move> moves;  // of the current chunk
    std::vector<double> cuts;
    std::vector<Vec3> ring_positions;
    std::vector<double> rho_ring;
    std::vector<Index> ring;
    std::vector<std::uint8_t> clip;
    FlatRing flat;
    CellWorkspace work;
  };

  bool surface_shift(const EvolvingMesh& e, const Mover& m, double exponent, double& shift, Scratch& w) const;
  //! One mover's step; true if it moves, to `move`.
  bool step_one(const EvolvingMesh& e, const FeatureStepOptions& options, const Mover& mv, Scratch& w,
                Move& move) const;
  void colour_movers(const HalfedgeMesh& mesh);
  bool colours_valid_ = false;

  const ReferenceMesh& r_;
  FeatureRelaxation mode_;
  std::vector<Line> lines_;
  std::vector<Mover> vertices_;
  std::vector<std::size_t> slot_;  // per E vertex: index in vertices_, or npos
  bool constant_density_ = true;
  std::vector<Scratch> scratch_;
  // Colour classes of the movers: class k is order_[class_start_[k] .. class_start_[k + 1]).
  std::vector<std::uint16_t> colour_;
  std::vector<std::uint16_t> used_;
  std::vector<std::size_t> order_;
  std::vector<std::size_t> class_start_;
  std::vector<std::uint8_t> moved_flag_;
};

}  // namespace isoremesh::relaxation
