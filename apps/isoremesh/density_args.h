// The density options shared by `isoremesh remesh` and `isoremesh density` (paper §3.1): the
// mode (uniform, curvature, or a file of per-vertex values), the curvature parameters, and a
// PLY vertex property as the user density.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "isoremesh/density.h"
#include "isoremesh/mesh.h"

namespace isoremesh::cli {

struct DensityArgs {
  std::string density;   //!< "uniform", "curvature" or a file name; empty: the command's default
  std::string property;  //!< PLY vertex property holding the user density
  DensityOptions options;
};

//! Registers --density, --contrast, --gradation, --density-floor, --density-percentile and
//! --density-property on `app`; `default_mode` is what an absent --density means.
void add_density_options(CLI::App* app, DensityArgs& args, const std::string& default_mode);

//! The DensityOptions for `input` (read from `input_path`): the user values come from the file
//! or from the PLY property. \throw InvalidOptions for conflicting options, InvalidInput if the
//! property is missing, ParseError/IOError from the density file.
DensityOptions make_density_options(const DensityArgs& args, const TriangleMesh& input,
                                    const std::string& input_path, const std::string& default_mode);

}  // namespace isoremesh::cli
