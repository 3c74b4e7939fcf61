// Triangle sampling (paper §4.2; ALGORITHM.md §6.1, §6.2): the number of surface samples of every
// reference triangle, with the quantization error carried to the next face of the same component
// in processing (Tipsify) order, and uniform random barycentric coordinates.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mesh/reference_mesh.h"
#include "mesh/rng.h"
#include "resample/partition.h"

namespace isoremesh {

//! Per-face sample counts S_T for the faces of R, processed in R's face order (after
//! pre-processing that is the Tipsify order). Within component c with budget
//! S_c = budget.surface_samples[c] and mass D_c, face T gets
//!   n_T = round(S_c·M_T/D_c) − round(S_c·M_{T−1}/D_c),
//! M_T the Kahan-summed cumulative mass D_T = area·(d0+d1+d2)/3 over the component's faces up to
//! T. This is the paper's "carry the signed rounding error to the next face", without drift:
//! counts are >= 0, Σ_T n_T == S_c exactly, and over any run of consecutive faces of one component
//! |Σ n_T − Σ S_c·D_T/D_c| <= 1. Faces of zero mass get 0.
//! \pre budget comes from partition_budget(R, ...).
std::vector<std::uint32_t> triangle_sample_counts(const ReferenceMesh& R, const ComponentBudget& budget);

//! Uniform random barycentric coordinates (paper §4.2): two uniforms in [0,1) sorted into
//! x1 <= x2, b = (x1, x2 − x1, 1 − x2). Every b_i is in [0,1] and, because the uniforms are
//! multiples of 2^-53, the three terms and their sum (== 1) are exact.
std::array<double, 3> uniform_barycentric(Rng& rng);

//! Random barycentric coordinates with density proportional to the linear interpolation of the
//! corner densities d (all > 0), paper §4.2 "non-uniform triangle sampling", by composition
//! (ALGORITHM.md §6.3 [R]): d(b) = Σ d_k b_k is a mixture of the densities ∝ b_k with weights
//! d_k/Σd, and ∝ b_k is Dirichlet(2,1,1): with three sorted uniforms u1 <= u2 <= u3,
//! b_k = u2, b_{k+1} = u3 − u2, b_{k+2} = 1 − u3. Exact sum 1, no root finding. Draws 4 uniforms.
std::array<double, 3> linear_density_barycentric(Rng& rng, const std::array<double, 3>& d);

}  // namespace isoremesh
