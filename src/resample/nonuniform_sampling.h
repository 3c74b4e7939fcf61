// Non-uniform triangle sampling (paper §4.2; ALGORITHM.md §6.3): barycentric coordinates with a
// density proportional to the linear interpolation d(b) = d1 b1 + d2 b2 + d3 b3 of the corner
// densities, by exact inversion of the marginal CDF of b1 (a cubic, solved by safeguarded Newton)
// and of the conditional CDF of b2 given b1 (a quadratic, by its cancellation-free root) [HLD04].
#pragma once

#include <array>

#include "mesh/reference_mesh.h"
#include "mesh/rng.h"
#include "resample/local_delaunay.h"

namespace isoremesh {

//! The transform of two uniforms (xi1, xi2) in [0,1] into barycentric coordinates distributed
//! with density ∝ d(b) on the triangle (all d_k > 0). With U = 1 − b1 the upper tail of b1 is
//! G(U)/Z, G(U) = d1 U²/2 + (s − d1) U³/3, s = (d2+d3)/2, Z = (d1+d2+d3)/6: U solves G(U) = Z·xi1;
//! then on y = b2 ∈ [0, U] the density is c0 + c1 y (c0 = d1 b1 + d3 U, c1 = d2 − d3) and
//! y = 2·xi2·M / (c0 + √(c0² + 2 c1 xi2 M)), M = c0 U + c1 U²/2. Monotone in each uniform, every
//! b_k in [0,1], b3 = (1 − b1) − b2 so that the sum is 1 to one rounding. Equal densities give
//! the classic b1 = 1 − √xi1.
Barycentric invert_linear_density(double xi1, double xi2, const std::array<double, 3>& d);

//! invert_linear_density of two uniforms from `rng` (the paper's method; 2 uniforms per draw).
Barycentric inversion_barycentric(Rng& rng, const std::array<double, 3>& d);

//! How candidates are drawn in faces whose corner densities differ; faces of equal corner
//! densities always use uniform_barycentric (§6.2), as the paper distinguishes the two cases.
enum class NonuniformMethod {
  inversion,    //!< invert_linear_density (paper §4.2)
  composition,  //!< linear_density_barycentric: mixture of Dirichlet(2,1,1) (ALGORITHM.md §6.3 [R])
};

//! The sampler of the mutual tessellation (MutualTessellationOptions::sampler) for R.density.
//! Holds a reference to R, which must outlive it.
BarycentricSampler density_sampler(const ReferenceMesh& R,
                                   NonuniformMethod method = NonuniformMethod::inversion);

}  // namespace isoremesh
