// The density field of pre-processing (paper §3.1; ALGORITHM.md §3): discrete Gaussian and
// absolute mean curvature [Dyn, Hormann, Kim, Levin 2001] with barycentric vertex areas, combined,
// clamped at a percentile, floored and contrasted, then graded by weighted Laplacian smoothing.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "isoremesh/density.h"
#include "mesh/reference_mesh.h"

namespace isoremesh {

//! Per-vertex discrete curvature of R (ALGORITHM.md §3.1). For an interior vertex with 1-ring
//! angles θ_j and barycentric area A/3: K = (2π − Σθ)/(A/3), |H| = ¼ Σ_i ℓ_i β_i/(A/3), β_i the
//! unsigned angle between the normals of the faces at edge i. On the boundary ([R]):
//! K = (π − Σθ)/(A/3) and H sums the interior edges only. Unreferenced vertices get 0.
struct VertexCurvature {
  std::vector<double> gaussian;   //!< K (signed)
  std::vector<double> mean;       //!< |H| (a magnitude: edges bend either way count alike)
  std::vector<double> angle_sum;  //!< Σθ at the vertex
  std::vector<double> area;       //!< A/3, the barycentric vertex area
  std::vector<std::uint8_t> boundary;
};
VertexCurvature compute_curvature(const ReferenceMesh& R);

//! The angle defect 2π − Σθ (π − Σθ on the boundary) summed over the vertices; for a closed
//! mesh this is 2π·χ (discrete Gauss–Bonnet) to round-off.
double total_angle_defect(const VertexCurvature& curvature);

//! The q-quantile (q in [0,1]) of `values` by nearest rank on the sorted values: q = 0 the
//! minimum, q = 1 the maximum. 0 for an empty vector.
double quantile(std::vector<double> values, double q);

//! c = α|K| + β|H|² per vertex.
std::vector<double> combine_curvature(const VertexCurvature& curvature, double alpha, double beta);

//! The clamp, floor and contrast of §3.2: with c_max the `percentile` quantile of the positive
//! values of c, d = d_min + (1 − d_min)·(min(c, c_max)/c_max)^γ ∈ [d_min, 1]; d = 1 everywhere
//! if no c is positive (a flat mesh). Scaling c by any positive factor leaves d unchanged.
std::vector<double> curvature_to_density(const std::vector<double>& c, double percentile, double floor,
                                         double contrast);

//! k Jacobi iterations of d_i ← d_i + λ(Σ_j w_ij d_j / Σ_j w_ij − d_i) over R's edges, w_ij = 1/ℓ_ij
//! (ALGORITHM.md §3.3 [R]). Every step is a convex combination, so the values never leave
//! [min d, max d], and a constant field is a fixed point. Unreferenced vertices keep their value.
void smooth_density(const ReferenceMesh& R, std::vector<double>& density, int iterations, double lambda);

//! Checks user values for n vertices: count, finite, positive. \throw InvalidInput naming
//! `name`, `values_name` and the first offending vertex.
void check_user_density(const std::vector<double>& values, std::size_t n, std::string_view values_name,
                        std::string_view name);

//! \throw InvalidOptions for parameters out of range (contrast <= 0, floor outside (0,1], ...).
void check_density_options(const DensityOptions& options);

//! The density of R's vertices for `options` (§3.2–§3.4). Curvature: c·diag² < 1e-9 counts as
//! flat (round-off), and a boundary vertex takes the mean c of its interior neighbours (its angle
//! defect is the boundary's turn, not surface curvature). User: `options.values[R.input_vertex[v]]`,
//! checked with check_user_density.
std::vector<double> density_field(const ReferenceMesh& R, const DensityOptions& options,
                                  std::string_view name);

}  // namespace isoremesh
