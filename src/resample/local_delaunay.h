// Per-triangle incremental Delaunay triangulation of the new samples (paper §4.4, ALGORITHM.md
// §8.1 and §6.4) after Guibas, Knuth & Sharir 1992: the reference triangle itself is the
// bounding "triangle at infinity", its edges are constraints, samples are placed by a walk,
// ε-checked against their containing sub-triangle, split in three and Lawson-legalized.
//
// Robustness: the barycentric coordinates are the truth. Orientation (the walk, the ε-check's
// strictness, flip validity) is decided exactly on the barycentric coordinates, so no
// sub-triangle is ever inverted or degenerate in barycentric (hence 3D) terms; only the
// in-circle test, which needs the metric, runs in the face's flattened 2D frame with a small
// relative tolerance.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "mesh/reference_mesh.h"
#include "mesh/rng.h"

namespace isoremesh {

using Barycentric = std::array<double, 3>;

//! Exact sign of det[a; b; c] for three points given by (homogeneous) barycentric coordinates
//! with respect to one reference face (non-negative entries, positive row sums): +1 if a, b, c
//! run counter-clockwise in the face's own orientation, 0 if collinear, −1 if clockwise.
//! A floating-point filter with an exact expansion-arithmetic fallback (Shewchuk-style);
//! exact unless products underflow.
int orient_barycentric(const Barycentric& a, const Barycentric& b, const Barycentric& c);

//! Points on one edge k of the face (from corner k to corner (k+1)%3): parameters t strictly
//! increasing in (0,1). By default t is measured from corner k (barycentric weight 1−t at corner
//! k, t at corner k+1). With from_end, t is measured from corner k+1 (weight t at corner k, 1−t at
//! k+1): the neighbour face across an edge passes the same numbers, so both faces hold
//! bit-identical points.
struct EdgePoints {
  std::span<const double> t;
  bool from_end = false;
};

//! Draws barycentric coordinates of one candidate sample in the given reference face (for
//! non-uniform density, §6.3). An empty function means uniform_barycentric.
using BarycentricSampler = std::function<Barycentric(Index face, Rng& rng)>;

//! ε-check schedule (§6.4): `tries_per_level` candidates at ε = eps, then at each smaller value
//! of 0.03, 0.01, 0.001, and finally at ε = 0 (strictly inside the containing sub-triangle,
//! decided exactly) up to `max_final_tries` before giving up.
struct LocalDelaunayOptions {
  double eps = 0.1;
  int tries_per_level = 1000;
  int max_final_tries = 1'000'000;
  //! In-circle flips need det > tolerance·permanent (relative); keeps Lawson from cycling on
  //! near-cocircular points.
  double incircle_tolerance = 1e-13;
};

//! Counters accumulated over all triangulate() calls of one LocalDelaunay.
struct LocalDelaunayStats {
  std::size_t samples = 0;      //!< samples inserted
  std::size_t rejected = 0;     //!< candidates refused by the ε-check
  std::size_t eps_lowered = 0;  //!< samples that needed a smaller ε than options.eps
  std::size_t flips = 0;
  std::size_t walk_steps = 0;
};

//! Reusable workspace: call triangulate() once per face; the results stay valid until the next
//! call. Buffers keep their capacity, so a loop over all faces does no per-face allocation.
class LocalDelaunay {
 public:
  //! Triangulates face `face` of R with the given edge points (inserted first, by splitting the
  //! boundary) and `count` interior samples drawn from `rng` (through `sampler` if non-empty),
  //! each accepted by the ε-check of the options. Local point ids: 0, 1, 2 are the face's
  //! corners, then the edge points of edges 0, 1, 2, each edge in order from corner k to
  //! corner k+1 (so a from_end list appears reversed), then the samples in insertion order.
  //! \throw InvalidInput if edge parameters are not strictly increasing in (0,1).
  //! \throw RemeshFailure if a sample cannot be placed after max_final_tries candidates.
  void triangulate(const ReferenceMesh& R, Index face, std::uint32_t count, Rng& rng,
                   const std::array<EdgePoints, 3>& edge_points = {}, const BarycentricSampler& sampler = {},
                   const LocalDelaunayOptions& options = {});

  //! Barycentric coordinates w.r.t. the face of every local point.
  [[nodiscard]] const std::vector<Barycentric>& points() const { return bary_; }
  [[nodiscard]] std::size_t num_edge_points() const { return num_edge_points_; }
  [[nodiscard]] std::size_t num_triangles() const { return tris_.size(); }
  //! Local point ids of sub-triangle i, counter-clockwise in the face's orientation.
  [[nodiscard]] const std::array<std::uint32_t, 3>& triangle(std::size_t i) const { return tris_[i].v; }
  [[nodiscard]] const LocalDelaunayStats& stats() const { return stats_; }

 private:
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};
  struct Tri {
    std::array<std::uint32_t, 3> v;  //!< counter-clockwise
    std::array<std::uint32_t, 3>
        n;  //!< n[i]: neighbour across the edge opposite v[i]; kNone on the face boundary
  };

  std::uint32_t add_point(const Barycentric& b);
  void insert_edge_points(Index face, int k, const EdgePoints& points);
  [[nodiscard]] std::uint32_t locate(const Barycentric& p, std::uint32_t start);
  [[nodiscard]] bool incircle_violated(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                                       std::uint32_t d) const;
  [[nodiscard]] bool should_flip(std::uint32_t t, int i) const;
  void flip(std::uint32_t t, int i);
  void replace_neighbor(std::uint32_t t, std::uint32_t old_n, std::uint32_t new_n);
  void split(std::uint32_t t, std::uint32_t p);
  void legalize_all();

  void setup_hint_grid(std::uint32_t count);
  [[nodiscard]] std::size_t hint_cell(const std::array<double, 2>& xy) const;
  [[nodiscard]] std::uint32_t nearby_point(std::size_t cell) const;

  std::vector<Barycentric> bary_;
  std::vector<std::array<double, 2>> xy_;  // flattened frame, |x1 - x0| = 1
  std::vector<std::uint32_t> vertex_tri_;  // per point: one incident triangle
  std::vector<Tri> tris_;
  // Jump-and-walk for large counts: a grid of square cells over the flattened frame remembers
  // the last point inserted in each cell, so a walk starts next to its target.
  std::vector<std::uint32_t> cell_point_;
  std::array<double, 2> grid_origin_{};
  double grid_inverse_cell_ = 0.0;
  std::size_t grid_nx_ = 0;
  std::size_t grid_ny_ = 0;
  std::vector<std::pair<std::uint32_t, int>> stack_;
  std::array<double, 2> corner2_{};
  std::size_t num_edge_points_ = 0;
  double incircle_tolerance_ = 1e-13;
  std::uint32_t walk_state_ = 1;
  LocalDelaunayStats stats_;
};

//! A one-face triangulation as plain arrays.
struct LocalTriangulation {
  std::vector<Barycentric> bary;                        //!< per local point: corners, edge points, samples
  std::vector<std::array<std::uint32_t, 3>> triangles;  //!< counter-clockwise, as the reference face
  std::size_t num_edge_points = 0;
};

//! Convenience wrapper around LocalDelaunay for one face (tests, tools): edge_points[k] are
//! parameters measured from corner k, strictly increasing in (0,1). See LocalDelaunay::triangulate.
LocalTriangulation triangulate_samples(const ReferenceMesh& R, Index face, std::uint32_t count, Rng& rng,
                                       const std::array<std::vector<double>, 3>& edge_points = {},
                                       double eps = 0.1);

}  // namespace isoremesh
