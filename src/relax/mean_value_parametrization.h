// Floater's mean value parametrisation of a disk-shaped triangle patch with a fixed circular
// boundary (paper §5 "Vertex relocation", after [SG03] and [Flo03]; ALGORITHM.md §10.1 step 3):
// the boundary goes to the unit circle by chord length, the interior solves the MVC system.
#pragma once

#include <span>
#include <vector>

#include "isoremesh/mesh.h"
#include "relax/ring_flattening.h"

namespace isoremesh::relaxation {

enum class ParametrizationStatus {
  ok,          //!< every triangle has positive orientation in the parameter domain
  degenerate,  //!< a zero-length edge or boundary chord, a straight angle, or non-finite input
  singular,    //!< the sparse LU factorisation failed
  folded,      //!< solved, but some triangle has non-positive area in the parameter domain
};

//! Parametrises the disk (positions, triangles) onto the unit disk. `boundary` is the boundary
//! loop in the triangles' orientation (each consecutive pair is an edge with its triangle on the
//! left); its vertices go to (cos φ, sin φ) with φ proportional to the cumulative chord length,
//! starting at φ = 0, so the parameter triangles come out counter-clockwise. The interior vertices
//! are the solution of u_i = Σ_j λ_ij u_j with the mean value weights
//! w_ij = (tan(α⁻/2) + tan(α⁺/2)) / |x_j − x_i|, solved by one sparse LU factorisation (Eigen)
//! for both coordinates. `uv` receives one point per vertex (also when the status is `folded`).
//! \pre the triangles form a connected, consistently oriented disk whose only boundary loop is
//! `boundary`, and every vertex is used by some triangle.
ParametrizationStatus mean_value_parametrization(std::span<const Vec3> positions,
                                                 std::span<const Triangle> triangles,
                                                 std::span<const Index> boundary, std::vector<Vec2>& uv);

//! tan(α/2) for the angle α between a and b, as |a×b| / (|a||b| + a·b): accurate for small
//! angles, where 1 − cos α would cancel. Infinite for a straight angle, NaN for a zero vector.
double tan_half_angle(const Vec3& a, const Vec3& b);

}  // namespace isoremesh::relaxation
