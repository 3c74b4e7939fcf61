// `isoremesh density INPUT OUT.ply`: the density field that `remesh` would use (paper §3.1,
// curvature or user values), written onto the input as the vertex property "density" with a
// colour ramp (red, green, blue), so that the field can be looked at before remeshing. Also the
// --density options shared with `remesh`.
#include "isoremesh/density.h"

#include <fmt/core.h>

#include <algorithm>
#include <iterator>
#include <memory>
#include <string>

#include "commands.h"
#include "density_args.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"

namespace isoremesh::cli {

void add_density_options(CLI::App* app, DensityArgs& args, const std::string& default_mode) {
  app->add_option(
      "--density", args.density,
      fmt::format("Density field: 'uniform', 'curvature' (from the input's curvature), or a text file "
                  "with one positive value per input vertex, one per line ('#' comments); default: {}",
                  default_mode));
  app->add_option(
         "--contrast", args.options.contrast,
         "Curvature density: contrast exponent γ applied to the clamped curvature; larger concentrates "
         "vertices more on curved regions")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_option(
         "--gradation", args.options.gradation,
         "Curvature density: smoothing iterations over the input's edges; more gives gentler size changes "
         "(and better triangles)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--density-floor", args.options.floor,
                  "Curvature density: density of flat regions relative to the most curved ones, in (0, 1]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app->add_option("--density-percentile", args.options.clamp_percentile,
                  "Curvature density: curvature is clamped at this quantile over the curved vertices "
                  "(removes outliers; "
                  "independent of the model's scale), in (0, 1]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app->add_option(
      "--density-property", args.property,
      "User density from this scalar vertex property of a PLY input (one positive value per vertex)");
}

DensityOptions make_density_options(const DensityArgs& args, const TriangleMesh& input,
                                    const std::string& input_path, const std::string& default_mode) {
  DensityOptions options = args.options;
  const std::string mode =
      args.density.empty() ? (args.property.empty() ? default_mode : "user") : args.density;
  if (!args.property.empty()) {
    if (!args.density.empty() && args.density != "user")
      throw InvalidOptions(
          fmt::format("--density {} and --density-property {} both give the density; use one", args.density,
                      args.property));
    const auto it = input.vertex_properties.find(args.property);
    if (it == input.vertex_properties.end()) {
      std::string available;
      for (const auto& [name, values] : input.vertex_properties)
        available += (available.empty() ? "" : ", ") + name;
      throw InvalidInput(fmt::format("{}: no vertex property '{}' (vertex properties: {})", input_path,
                                     args.property, available.empty() ? "none" : available));
    }
    options.mode = DensityMode::user;
    options.values = it->second;
    options.values_name = fmt::format("the vertex property '{}'", args.property);
    return options;
  }
  if (mode == "user")
    throw InvalidOptions("--density user needs --density-property NAME (or give a density file)");
  if (parse_density_mode(mode, options.mode)) return options;
  options.mode = DensityMode::user;
  options.values = read_density_file(mode);
  options.values_name = fmt::format("the density file {}", mode);
  return options;
}

namespace {

struct DensityCommandArgs {
  std::string input;
  std::string output;
  std::string values;
  bool triangulate = false;
  bool ascii = false;
  bool quiet = false;
  DensityArgs density;
};

int run_density(const DensityCommandArgs& args) {
  if (format_from_path(args.output) != MeshFormat::ply)
    throw InvalidOptions(
        fmt::format("{}: the output must be a .ply file (only PLY stores vertex properties)", args.output));
  ReadOptions read_options;
  read_options.triangulate_polygons = args.triangulate;
  TriangleMesh mesh = read_mesh(args.input, read_options);
  const DensityOptions options = make_density_options(args.density, mesh, args.input, "curvature");
  std::vector<double> density = compute_density(mesh, options, args.input);
  const DensityStats stats = density_stats(density, options.mode);

  mesh.vertex_properties.erase("density");
  std::vector<double> red(density.size()), green(density.size()), blue(density.size());
  for (std::size_t v = 0; v < density.size(); ++v) {
    const auto rgb = density_colour(density[v], stats.min, stats.max);
    red[v] = rgb[0];
    green[v] = rgb[1];
    blue[v] = rgb[2];
  }
  mesh.vertex_properties["red"] = std::move(red);
  mesh.vertex_properties["green"] = std::move(green);
  mesh.vertex_properties["blue"] = std::move(blue);
  mesh.vertex_properties["density"] = density;
  WriteOptions write_options;
  write_options.ascii = args.ascii;
  write_mesh(args.output, mesh, write_options);

  if (!args.values.empty()) {
    std::string text = fmt::format("# isoremesh density: one value per input vertex ({})\n", args.input);
    for (double d : density) fmt::format_to(std::back_inserter(text), "{}\n", d);
    write_text_file(args.values, text);
  }

  if (!args.quiet) {
    const char* mode = options.mode == DensityMode::curvature ? "curvature"
                       : options.mode == DensityMode::user    ? "user"
                                                              : "uniform";
    fmt::print("isoremesh: {} -> {}\n", args.input, args.output);
    fmt::print("  density  {} over {} vertices: min {:.4g}  max {:.4g}  mean {:.4g}  (max/min {:.3g})\n",
               mode, stats.vertices, stats.min, stats.max, stats.mean, stats.ratio());
    fmt::print("           percentiles 5% {:.4g}  25% {:.4g}  50% {:.4g}  75% {:.4g}  95% {:.4g}\n",
               stats.p05, stats.p25, stats.p50, stats.p75, stats.p95);
    fmt::print("           colour: blue = {:.4g} ... red = {:.4g}\n", stats.min, stats.max);
  }
  return kExitOk;
}

}  // namespace

Command add_density_command(CLI::App& parent) {
  auto args = std::make_shared<DensityCommandArgs>();
  Command command;
  CLI::App* app = parent.add_subcommand("density",
                                        "Compute the density field remesh would use (curvature by default, "
                                        "or user values) and write INPUT with it "
                                        "to OUTPUT.ply as the vertex property 'density' plus a blue-to-red "
                                        "colour (red, green, blue), to look at "
                                        "before remeshing.");
  app->add_option("input", args->input, "Input mesh: an orientable 2-manifold triangle mesh")->required();
  app->add_option("output", args->output, "Output .ply file")->required();
  add_density_options(app, args->density, "curvature");
  app->add_option("--values", args->values,
                  "Also write the density as a text file (one value per vertex), usable as --density FILE");
  app->add_flag("--triangulate", args->triangulate,
                "Fan-triangulate input polygons instead of rejecting them");
  app->add_flag("--ascii", args->ascii, "Write the PLY as text");
  app->add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
  command.app = app;
  command.run = [args] { return run_density(*args); };
  return command;
}

}  // namespace isoremesh::cli
