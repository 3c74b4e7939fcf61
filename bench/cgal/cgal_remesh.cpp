// Reference run for the benchmark: CGAL's isotropic remeshing (Botsch & Kobbelt 2004 as implemented
// in CGAL::Polygon_mesh_processing::isotropic_remeshing, CGAL 5.5) on the same input, at a target edge
// length chosen to reach a requested vertex count. Benchmark-only: not part of the library or the CLI.
//
// Usage:
//   cgal_remesh IN OUT --edge-length L [--features DEG] [--iterations K]   one timed run at length L
//   cgal_remesh IN OUT --vertices N    [--features DEG] [--iterations K]   calibrate L for N, write OUT
// Prints one JSON object on stdout: vertices and faces reached, the edge length, per-stage seconds, and
// in --vertices mode the calibration runs. OUT is written as binary PLY with double coordinates (what
// isoremesh writes by default), whatever its extension.
//
// Calibration (--vertices): CGAL's remesher takes an edge length, not a vertex count. The first guess
// comes from the area A: a mesh of equilateral triangles with edge L has about 2N faces of area
// (sqrt(3)/4) L^2, so L0 = sqrt(2A / (sqrt(3) N)). Each further guess is a secant step on
// log(vertices) against log(L), starting from the ideal slope -2, until the count is within --tolerance
// (default 0.25 %) of N or --max-runs runs (default 8) are spent; the closest run is kept. Every run
// starts from the unmodified input.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Edge = Mesh::Edge_index;
namespace PMP = CGAL::Polygon_mesh_processing;

struct Args {
  std::string input;
  std::string output;
  double edge_length = 0.0;
  std::size_t vertices = 0;
  double features_deg = -1.0;
  unsigned iterations = 10;
  double tolerance = 0.0025;
  int max_runs = 8;
};

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "cgal_remesh: " << message << "\n"
            << "usage: cgal_remesh IN OUT (--edge-length L | --vertices N) [--features DEG] [--iterations K]"
               " [--tolerance T] [--max-runs R]\n";
  std::exit(2);
}

double parse_number(const char* text, const char* what) {
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value)) usage(std::string("bad value for ") + what);
  return value;
}

Args parse(int argc, char** argv) {
  Args args;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) {
      if (i + 1 >= argc) usage(std::string("missing value for ") + what);
      return parse_number(argv[++i], what);
    };
    if (a == "--edge-length") {
      args.edge_length = value("--edge-length");
    } else if (a == "--vertices") {
      args.vertices = static_cast<std::size_t>(value("--vertices"));
    } else if (a == "--features") {
      args.features_deg = value("--features");
    } else if (a == "--iterations") {
      args.iterations = static_cast<unsigned>(value("--iterations"));
    } else if (a == "--tolerance") {
      args.tolerance = value("--tolerance");
    } else if (a == "--max-runs") {
      args.max_runs = static_cast<int>(value("--max-runs"));
    } else if (!a.empty() && a[0] == '-') {
      usage("unknown option " + a);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) usage("expected IN and OUT");
  args.input = positional[0];
  args.output = positional[1];
  if ((args.edge_length > 0.0) == (args.vertices > 0))
    usage("give exactly one of --edge-length and --vertices");
  if (args.max_runs < 1) usage("--max-runs must be positive");
  return args;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Binary little-endian PLY with double coordinates, like isoremesh's default output, so that both
// sides pay the same for writing. (CGAL's own Surface_mesh writer also dumps every property map.)
void write_binary_ply(const std::string& path, const Mesh& mesh) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot open " + path + " for writing");
  out << "ply\nformat binary_little_endian 1.0\ncomment CGAL isotropic_remeshing (isoremesh benchmark)\n"
      << "element vertex " << mesh.number_of_vertices() << "\nproperty double x\nproperty double y\n"
      << "property double z\nelement face " << mesh.number_of_faces()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<std::int32_t> index(mesh.num_vertices(), -1);
  std::vector<char> buffer;
  buffer.reserve(mesh.number_of_vertices() * 24 + mesh.number_of_faces() * 13);
  auto put = [&buffer](const void* data, std::size_t size) {
    const char* bytes = static_cast<const char*>(data);
    buffer.insert(buffer.end(), bytes, bytes + size);
  };
  std::int32_t next = 0;
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    const double xyz[3] = {p.x(), p.y(), p.z()};
    put(xyz, sizeof xyz);
    index[static_cast<std::size_t>(v)] = next++;
  }
  for (const auto f : mesh.faces()) {
    const unsigned char three = 3;
    put(&three, 1);
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      const std::int32_t i = index[static_cast<std::size_t>(v)];
      put(&i, sizeof i);
    }
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  if (!out.good()) throw std::runtime_error("cannot write " + path);
}

struct RunResult {
  double edge_length = 0.0;
  std::size_t vertices = 0;
  std::size_t faces = 0;
  double seconds_features = 0.0;
  double seconds_remesh = 0.0;
  std::size_t sharp_edges = 0;  //!< input edges detect_sharp_edges marked
};

// One remeshing of a copy of the input at the given edge length; the result stays in `mesh`.
RunResult remesh_once(const Mesh& input, const Args& args, double edge_length, Mesh& mesh) {
  RunResult r;
  r.edge_length = edge_length;
  mesh = input;
  auto start = std::chrono::steady_clock::now();
  auto constrained = mesh.add_property_map<Edge, bool>("e:is_constrained", false).first;
  if (args.features_deg >= 0.0) PMP::detect_sharp_edges(mesh, args.features_deg, constrained);
  r.seconds_features = seconds_since(start);
  for (const auto e : mesh.edges())
    if (constrained[e]) ++r.sharp_edges;
  start = std::chrono::steady_clock::now();
  // Constrained (sharp) edges may be split and collapsed but stay on their polylines; their vertices
  // slide along them (relax_constraints), the way isoremesh keeps features while resampling them.
  PMP::isotropic_remeshing(faces(mesh), edge_length, mesh,
                           CGAL::parameters::number_of_iterations(args.iterations)
                               .edge_is_constrained_map(constrained)
                               .protect_constraints(false)
                               .relax_constraints(true));
  r.seconds_remesh = seconds_since(start);
  mesh.remove_property_map(constrained);
  mesh.collect_garbage();
  r.vertices = mesh.number_of_vertices();
  r.faces = mesh.number_of_faces();
  return r;
}

std::string json_run(const RunResult& r) {
  std::ostringstream s;
  s.precision(17);
  s << "{\"edge_length\": " << r.edge_length << ", \"vertices\": " << r.vertices << ", \"faces\": " << r.faces
    << ", \"sharp_edges\": " << r.sharp_edges << ", \"features_seconds\": " << r.seconds_features
    << ", \"remesh_seconds\": " << r.seconds_remesh << "}";
  return s.str();
}

int run(const Args& args) {
  auto start = std::chrono::steady_clock::now();
  Mesh input;
  if (!CGAL::IO::read_polygon_mesh(args.input, input) || input.is_empty())
    throw std::runtime_error("cannot read " + args.input);
  if (!CGAL::is_triangle_mesh(input)) throw std::runtime_error(args.input + " is not a triangle mesh");
  const double read_seconds = seconds_since(start);

  Mesh mesh;
  RunResult best;
  std::vector<RunResult> calibration;
  if (args.edge_length > 0.0) {
    best = remesh_once(input, args, args.edge_length, mesh);
  } else {
    const double target = static_cast<double>(args.vertices);
    const double area = PMP::area(input);
    double length = std::sqrt(2.0 * area / (std::sqrt(3.0) * target));
    Mesh best_mesh;
    for (int run_index = 0; run_index < args.max_runs; ++run_index) {
      const RunResult r = remesh_once(input, args, length, mesh);
      calibration.push_back(r);
      const double error = std::abs(static_cast<double>(r.vertices) - target);
      if (calibration.size() == 1 || error < std::abs(static_cast<double>(best.vertices) - target)) {
        best = r;
        std::swap(best_mesh, mesh);
      }
      if (error <= args.tolerance * target) break;
      double slope = -2.0;
      if (calibration.size() >= 2) {
        const RunResult& a = calibration[calibration.size() - 2];
        const double dl = std::log(r.edge_length) - std::log(a.edge_length);
        const double dn =
            std::log(static_cast<double>(r.vertices)) - std::log(static_cast<double>(a.vertices));
        // A secant slope far from -2 comes from the count's jitter, not from the trend.
        if (std::abs(dl) > 1e-12 && dn / dl < -1.0 && dn / dl > -4.0) slope = dn / dl;
      }
      double step = (std::log(target) - std::log(static_cast<double>(r.vertices))) / slope;
      step = std::max(-0.5, std::min(0.5, step));
      length = r.edge_length * std::exp(step);
    }
    std::swap(mesh, best_mesh);
  }

  start = std::chrono::steady_clock::now();
  write_binary_ply(args.output, mesh);
  const double write_seconds = seconds_since(start);

  std::ostringstream s;
  s.precision(17);
  s << "{\"input\": \"" << args.input << "\", \"output\": \"" << args.output
    << "\", \"input_vertices\": " << input.number_of_vertices() << ", \"iterations\": " << args.iterations
    << ", \"features_deg\": " << args.features_deg << ", \"result\": " << json_run(best)
    << ", \"read_seconds\": " << read_seconds << ", \"write_seconds\": " << write_seconds;
  if (!calibration.empty()) {
    s << ", \"target_vertices\": " << args.vertices << ", \"calibration\": [";
    for (std::size_t i = 0; i < calibration.size(); ++i) s << (i ? ", " : "") << json_run(calibration[i]);
    s << "]";
  }
  s << "}\n";
  std::cout << s.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  try {
    return run(args);
  } catch (const std::exception& e) {
    std::cerr << "cgal_remesh: error: " << e.what() << "\n";
    return 1;
  }
}
