//! \file density.h
//! The density field of adaptive remeshing (paper §3.1): uniform, estimated from the discrete
//! curvature of the input [Dyn, Hormann, Kim, Levin 2001], or given per input vertex by the user.
//! The output's areal vertex density follows the density d (only ratios matter): the spacing of
//! the output vertices goes like d^(-1/2).
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh {

enum class DensityMode {
  uniform,    //!< d = 1 everywhere
  curvature,  //!< from the discrete Gaussian and absolute mean curvature (ALGORITHM.md §3)
  user,       //!< DensityOptions::values, one positive value per input vertex
};

//! How the density field is made. The curvature parameters follow ALGORITHM.md §3.2–§3.3:
//! c = α|K| + β|H|² (α = β = 1/2), clamped at a percentile of c over the curved vertices
//! (scale-independent),
//! ĉ = c / c_max ∈ [0,1], d = d_min + (1 − d_min)·ĉ^γ, then `gradation` Jacobi iterations of
//! edge-weighted Laplacian smoothing with step `smoothing_step`. The defaults (γ = 2, d_min = 0.07,
//! 95th percentile, 10 iterations) were tuned on the horse (48k → 6k vertices) and Igea (8k → 10k):
//! they lower the Hausdorff error by about 35–40% against uniform remeshing at the same count.
struct DensityOptions {
  DensityMode mode = DensityMode::uniform;
  double contrast = 2.0;           //!< γ > 0: larger concentrates the samples more on curved regions
  int gradation = 10;              //!< smoothing iterations k >= 0 (more: gentler density changes)
  double floor = 0.07;             //!< d_min in (0, 1]: flat regions keep this share of the peak density
  double clamp_percentile = 0.95;  //!< c_max is this quantile of c over the curved vertices, in (0, 1]
  double smoothing_step = 0.5;     //!< λ in (0, 1]
  //! Curvature mode: the Gaussian and mean curvature weights α, β >= 0.
  double gaussian_weight = 0.5;
  double mean_weight = 0.5;
  //! User mode: one finite, positive value per input vertex, used as given (no floor, clamp,
  //! contrast or smoothing).
  std::vector<double> values;
  //! How error messages name the user values (e.g. the density file or the PLY property).
  std::string values_name = "the user density";
};

//! The parsed name of a density mode ("uniform", "curvature", "user"); returns false otherwise.
bool parse_density_mode(std::string_view text, DensityMode& mode);

//! Statistics of a density field over the vertices of the reference mesh.
struct DensityStats {
  DensityMode mode = DensityMode::uniform;
  std::size_t vertices = 0;
  double min = 0.0, max = 0.0, mean = 0.0;
  //! Quantiles at 5%, 25%, 50%, 75%, 95% (nearest rank).
  double p05 = 0.0, p25 = 0.0, p50 = 0.0, p75 = 0.0, p95 = 0.0;
  //! max / min: how much denser than the sparsest region the densest one is sampled.
  [[nodiscard]] double ratio() const { return min > 0.0 ? max / min : 0.0; }
};

DensityStats density_stats(const std::vector<double>& density, DensityMode mode = DensityMode::uniform);

//! The density of every vertex of `mesh` as remesh() would use it with `options` (vertices no face
//! uses get the floor, or their user value). The mesh must pass validate_mesh().
//! \throw InvalidInput if the mesh is invalid or the user values are missing, of the wrong count,
//!        non-finite or not positive (the message names `name`, the values and the vertex).
//! \throw InvalidOptions if a parameter is out of range.
std::vector<double> compute_density(const TriangleMesh& mesh, const DensityOptions& options,
                                    std::string_view name = "input");

//! Reads a density file: plain text, one finite positive number per line, for the vertices in
//! order; blank lines and lines starting with '#' are ignored.
//! \throw IOError if the file cannot be read; ParseError (file and line) for a line that is not
//!        one finite positive number.
std::vector<double> read_density_file(const std::filesystem::path& path);

//! A colour for a density value, for looking at the field: `density` mapped linearly from
//! [lo, hi] onto a blue → cyan → green → yellow → red ramp, as 8-bit RGB.
std::array<unsigned char, 3> density_colour(double density, double lo, double hi);

}  // namespace isoremesh
