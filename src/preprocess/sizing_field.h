// Graded sizing fields over R [R, beyond the paper], shared by the feature grading and the
// surface grading: the spacing a density gives, R's vertex adjacency, the multi-source Dijkstra
// for min_s(size_s + gradation · dist(s, v)), and the density raise that makes the spacing follow it.
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "mesh/reference_mesh.h"

namespace isoremesh::sizing {

//! ∫ d dA over R, d linear on each face.
double density_mass(const ReferenceMesh& r, const std::vector<double>& d);

//! Spacing of n samples of a density of mass `mass` where the density is d: sqrt(2M / (√3 n d)).
inline double spacing(double mass, double n, double d) {
  return std::sqrt(2.0 * mass / (std::numbers::sqrt3 * n * d));
}

//! R's vertex adjacency in CSR form (interior edges appear twice, which is harmless).
struct VertexNeighbours {
  std::vector<Index> offset;
  std::vector<Index> neighbour;
};
VertexNeighbours vertex_neighbours(const ReferenceMesh& r);

//! Lowers `size` (per vertex; +inf where there is no source) to the graded field: every finite
//! entry is a source, and size[w] becomes min(size[w], size[u] + gradation·|uw|) along R's edges.
//! Growth stops at h_max (the largest budget spacing: beyond it the field changes nothing).
void propagate(const ReferenceMesh& r, const VertexNeighbours& neighbours, double gradation, double h_max,
               std::vector<double>& size);

//! The density that makes the spacing follow `size` where it is below the budget spacing of
//! `base` at mass `mass` for n samples: base·min(cap, (h / size)²); `base` elsewhere.
struct Raise {
  std::vector<double> density;
  std::size_t raised = 0;   //!< vertices whose density was raised
  double max_factor = 1.0;  //!< the largest factor applied
};
Raise raise_density(const std::vector<double>& base, const std::vector<double>& size, double mass, double n,
                    double cap);

}  // namespace isoremesh::sizing
