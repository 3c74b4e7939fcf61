// `isoremesh generate SHAPE OUTPUT [-n N]`: writes one of the library's procedural test meshes
// (include/isoremesh/shapes.h), so the tool can be tried and benchmarked without model files.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "commands.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"
#include "isoremesh/shapes.h"

namespace isoremesh::cli {

namespace {

struct GenerateArgs {
  std::string shape;
  std::string output;
  std::size_t vertices = 0;  // 0: the shape's default
  std::uint64_t seed = 1;
  int holes = 3;
  bool single_precision = false;
  bool ascii = false;
  bool quiet = false;
  CLI::Option* seed_option = nullptr;
  CLI::Option* holes_option = nullptr;
};

// A shape family with one size parameter whose vertex count grows with it.
struct Shape {
  std::string name;
  std::string description;
  std::size_t default_vertices;  // 0: fixed size
  int min_size;
  int max_size;
  std::function<TriangleMesh(int size, const GenerateArgs& args)> make;
};

int rounded(double x) { return static_cast<int>(std::lround(x)); }

const std::vector<Shape>& shapes_table() {
  using namespace isoremesh::shapes;
  // Cylinders of radius 0.5 and height 2 with about square cells: rings ≈ segments·h / (2π·r).
  const auto rings_for = [](int segments) { return std::max(1, rounded(segments * 2.0 / std::numbers::pi)); };
  static const std::vector<Shape> table{
      {"bumpy-torus", "scan-like genus-1 torus with random bumps (marching tetrahedra; --seed)", 50'000, 0, 0,
       nullptr},
      {"icosphere", "subdivided icosahedron on the unit sphere (10·4^k + 2 vertices)", 2562, 0, 10,
       [](int k, const GenerateArgs&) { return icosphere(k); }},
      {"torus", "torus R = 1, r = 0.35 on a regular angle grid", 5000, 3, 100'000,
       [](int nv, const GenerateArgs&) { return uv_torus(1.0, 0.35, std::max(3, rounded(nv / 0.35)), nv); }},
      {"genus3", "smooth closed surface of genus 3 (three blended tori)", 20'000, 8, 1000,
       [](int resolution, const GenerateArgs&) { return genus_surface(3, resolution); }},
      {"cylinder", "open cylinder r = 0.5, h = 2 (two boundary loops)", 2000, 3, 100'000,
       [rings_for](int segments, const GenerateArgs&) {
         return open_cylinder(0.5, 2.0, segments, rings_for(segments));
       }},
      {"capped-cylinder", "closed cylinder r = 0.5, h = 2 with flat caps (two circular creases)", 2000, 3,
       100'000,
       [rings_for](int segments, const GenerateArgs&) {
         return capped_cylinder(0.5, 2.0, segments, rings_for(segments));
       }},
      {"cube", "cube [-1, 1]^3 (8 corners, 12 creases)", 2402, 1, 1000,
       [](int n, const GenerateArgs&) { return cube(n); }},
      {"plate-with-hole", "unit square plate with a round hole (open, two boundary loops)", 2000, 4, 1000,
       [](int resolution, const GenerateArgs&) { return plane_with_hole(1.0, 0.25, resolution); }},
      {"disk-with-holes", "row of square cells with round holes (--holes H; 1 + H boundary loops)", 3000, 4,
       1000,
       [](int resolution, const GenerateArgs& args) { return disk_with_holes(args.holes, resolution); }},
      {"two-components", "icosphere + disjoint torus (fixed size)", 0, 0, 0,
       [](int, const GenerateArgs&) { return two_components(); }},
      {"skinny-plane", "unit square of needle and sliver triangles", 133, 2, 100'000,
       [](int needles, const GenerateArgs&) { return skinny_plane(needles); }},
  };
  return table;
}

// The size parameter whose mesh has the vertex count nearest to `target`: double until the count
// reaches it, then bisect (the counts grow with the parameter).
TriangleMesh fit(const Shape& shape, std::size_t target, const GenerateArgs& args) {
  const auto count = [&](int size) { return shape.make(size, args).num_vertices(); };
  int lo = shape.min_size;
  if (count(lo) >= target) return shape.make(lo, args);
  int hi = lo;
  while (count(hi) < target) {
    if (hi == shape.max_size)
      throw InvalidOptions(
          fmt::format("generate: {} cannot have as many as {} vertices", shape.name, target));
    lo = hi;
    hi = std::min(shape.max_size, std::max(hi + 1, 2 * hi));
  }
  while (hi - lo > 1) {  // count(lo) < target <= count(hi)
    const int mid = lo + (hi - lo) / 2;
    (count(mid) < target ? lo : hi) = mid;
  }
  TriangleMesh below = shape.make(lo, args);
  TriangleMesh above = shape.make(hi, args);
  return target - below.num_vertices() < above.num_vertices() - target ? below : above;
}

std::string shape_help() {
  std::string help = "Shape to generate:";
  for (const Shape& shape : shapes_table()) {
    help += fmt::format("\n  {:<16} {}", shape.name, shape.description);
    if (shape.default_vertices != 0) help += fmt::format(" [~{} vertices]", shape.default_vertices);
  }
  return help;
}

int run_generate(const GenerateArgs& args) {
  const auto& table = shapes_table();
  const auto shape =
      std::find_if(table.begin(), table.end(), [&](const Shape& s) { return s.name == args.shape; });
  if (shape == table.end()) throw InvalidOptions(fmt::format("generate: unknown shape '{}'", args.shape));
  if (args.seed_option->count() > 0 && shape->name != "bumpy-torus")
    throw InvalidOptions(fmt::format("generate: --seed applies to bumpy-torus only, not {}", shape->name));
  if (args.holes_option->count() > 0 && shape->name != "disk-with-holes")
    throw InvalidOptions(
        fmt::format("generate: --holes applies to disk-with-holes only, not {}", shape->name));
  if (args.vertices != 0 && shape->default_vertices == 0)
    throw InvalidOptions(fmt::format("generate: {} has a fixed size; drop --vertices", shape->name));

  const std::size_t target = args.vertices != 0 ? args.vertices : shape->default_vertices;
  TriangleMesh mesh;
  if (shape->name == "bumpy-torus") {
    if (target < 2000 || target > 20'000'000)
      throw InvalidOptions(
          fmt::format("generate: bumpy-torus takes 2000 to 20000000 vertices, not {}", target));
    mesh = shapes::bumpy_torus(static_cast<int>(target), args.seed);
  } else if (shape->default_vertices == 0) {
    mesh = shape->make(0, args);
  } else {
    mesh = fit(*shape, target, args);
  }

  WriteOptions options;
  options.single_precision = args.single_precision;
  options.ascii = args.ascii;
  write_mesh(args.output, mesh, options);
  if (!args.quiet)
    fmt::print("{}: {} vertices, {} faces -> {}\n", shape->name, mesh.num_vertices(), mesh.num_faces(),
               args.output);
  return kExitOk;
}

}  // namespace

Command add_generate_command(CLI::App& parent) {
  auto args = std::make_shared<GenerateArgs>();
  std::vector<std::string> names;
  for (const Shape& shape : shapes_table()) names.push_back(shape.name);
  CLI::App* app = parent.add_subcommand(
      "generate",
      "Write a procedural test mesh (manifold, consistently oriented, known topology) to OUTPUT.\n"
      "Formats (by extension): .obj .off .ply .stl. The same arguments always give the same mesh.");
  app->add_option("shape", args->shape, shape_help())->required()->check(CLI::IsMember(names));
  app->add_option("output", args->output, "Output mesh; written to a temporary file, then renamed")
      ->required();
  app->add_option("-n,--vertices", args->vertices,
                  "Approximate number of vertices (the nearest the shape's grid allows; default per shape)")
      ->check(CLI::PositiveNumber);
  args->seed_option =
      app->add_option("--seed", args->seed, "Seed of the bumps of bumpy-torus: the same seed, the same mesh")
          ->capture_default_str();
  args->holes_option = app->add_option("--holes", args->holes, "Number of holes of disk-with-holes")
                           ->capture_default_str()
                           ->check(CLI::Range(0, 64));
  app->add_flag("--single-precision", args->single_precision, "Write coordinates as 32-bit floats");
  app->add_flag("--ascii", args->ascii, "Write PLY and STL as text instead of binary");
  app->add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
  Command command;
  command.app = app;
  command.run = [args] { return run_generate(*args); };
  return command;
}

}  // namespace isoremesh::cli
