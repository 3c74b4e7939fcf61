// The restricted Voronoi cell of a vertex in its flattened 1-ring and its weighted centroid
// (paper §5 after Surazhsky et al. 2003; ALGORITHM.md §9): circumcentres of the fan triangles,
// clipped at constrained link edges, density by clamped barycentric interpolation, and the
// location of the centroid in the fan (with the step shortened if it leaves the ring).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "relax/ring_flattening.h"

namespace isoremesh::relaxation {

enum class CellStatus {
  ok,
  degenerate,         //!< a fan triangle has no positive area (sector angle >= π or collinear)
  self_intersecting,  //!< the cell polygon crosses itself (the ring is far from Delaunay)
  no_mass,            //!< the weighted area is not positive (empty after clipping, zero density)
};

//! Reusable storage, one per worker, so the per-vertex loop does not allocate.
struct CellWorkspace {
  std::vector<Vec2> polygon;
  std::vector<Vec2> scratch;
  std::vector<double> rho;
};

struct CellCentroid {
  CellStatus status = CellStatus::degenerate;
  Vec2 centroid;      //!< v*, relative to the centre (the origin of the flattened ring)
  double mass = 0.0;  //!< ∫ρ over the cell
};

//! The circumcentre of the triangle (0, a, b); requires cross(a, b) != 0.
inline Vec2 circumcentre_with_origin(Vec2 a, Vec2 b) {
  const double inv = 0.5 / cross(a, b);
  const double aa = dot(a, a);
  const double bb = dot(b, b);
  return {(b.y * aa - a.y * bb) * inv, (a.x * bb - b.x * aa) * inv};
}

//! The Voronoi cell of the origin: polygon of the circumcentres of the fan triangles, each link
//! edge i (from q_i to q_{i+1}) with clip[i] != 0 clipping it to the origin's side. clip may be
//! empty (no clipping). Returns degenerate if a fan triangle is not positively oriented.
CellStatus voronoi_cell(const FlatRing& ring, std::span<const std::uint8_t> clip, CellWorkspace& work);

//! True if no two non-adjacent edges of the closed polygon cross properly.
bool is_simple_polygon(std::span<const Vec2> polygon);

//! Density at p by barycentric interpolation of (rho_centre, rho_ring[i], rho_ring[i+1]) in the
//! fan sector holding p's direction, with the coordinates clamped to the triangle.
double density_in_fan(const FlatRing& ring, double rho_centre, std::span<const double> rho_ring, Vec2 p);

//! Centroid and mass of a polygon with the given vertex densities, triangulated as the fan
//! (0, c_i, c_{i+1}) with density rho_centre at the origin, linear inside each triangle.
CellCentroid fan_weighted_centroid(std::span<const Vec2> polygon, std::span<const double> rho_polygon,
                                   double rho_centre);

//! Centroid and area of a polygon of constant density (fan_weighted_centroid with all densities
//! equal, without the density arithmetic): mass is the area.
CellCentroid fan_centroid(std::span<const Vec2> polygon);

//! The whole step: cell, densities at its vertices, simplicity check, weighted centroid. An
//! empty rho_ring means constant density (rho_centre is then ignored).
CellCentroid weighted_cell_centroid(const FlatRing& ring, double rho_centre, std::span<const double> rho_ring,
                                    std::span<const std::uint8_t> clip, CellWorkspace& work);

//! The optimal Delaunay triangulation (ODT) position of the origin in its flattened fan
//! [Chen & Xu 2004; Alliez et al. 2005]: Σ_i m_i c_i / Σ_i m_i over the fan triangles
//! (0, q_i, q_{i+1}) with circumcentres c_i and masses m_i = area_i · (rho_centre + rho_ring[i] +
//! rho_ring[i+1]) (an empty rho_ring: the areas alone). This is where the piecewise linear
//! interpolant of |x|² over the fan deviates least from it, which favours wide angles rather than
//! equal cell masses. Needs no Voronoi cell, so clipping does not arise. Status degenerate if a
//! fan triangle is not positively oriented, no_mass if the mass is not positive.
CellCentroid odt_centre(const FlatRing& ring, double rho_centre, std::span<const double> rho_ring);

struct FanLocation {
  int sector = 0;                       //!< j: the target lies in the fan triangle (v, w_j, w_{j+1})
  std::array<double, 3> beta{1, 0, 0};  //!< barycentric w.r.t. (0, q_j, q_{j+1}), all >= 0
  Vec2 target;                          //!< the (possibly shortened) target
  bool shortened = false;               //!< the centroid lay outside the ring
};

//! Locates target in the fan. A target beyond the ring is pulled back along its ray to
//! `shrink` times the distance at which the ray leaves the ring (ALGORITHM.md §9 [R]).
FanLocation locate_in_fan(const FlatRing& ring, Vec2 target, double shrink = 0.9);

}  // namespace isoremesh::relaxation
