// validate_mesh(): each problem class on a small procedural mesh with a known answer (the
// message names the mesh and the element), valid meshes of several topologies pass, and
// unreferenced vertices are dropped with faces and vertex properties remapped.
#include "isoremesh/validate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "mesh/reference_mesh.h"
#include "mesh/validated_adjacency.h"

namespace isoremesh {
namespace {

TriangleMesh octahedron() {
  TriangleMesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

TriangleMesh tetrahedron() {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  return m;
}

// An open n x n grid in the plane z = 0 (one boundary loop).
TriangleMesh grid(int n) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) m.positions.push_back({static_cast<double>(i), static_cast<double>(j), 0.0});
  }
  const auto id = [n](int i, int j) { return static_cast<Index>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

// A closed torus of u x v quads (genus 1).
TriangleMesh torus(int u, int v) {
  TriangleMesh m;
  const double pi = std::numbers::pi;
  for (int j = 0; j < v; ++j) {
    for (int i = 0; i < u; ++i) {
      const double a = 2 * pi * i / u;
      const double b = 2 * pi * j / v;
      m.positions.push_back({(3 + std::cos(b)) * std::cos(a), (3 + std::cos(b)) * std::sin(a), std::sin(b)});
    }
  }
  const auto id = [u, v](int i, int j) { return static_cast<Index>(((j + v) % v) * u + (i + u) % u); };
  for (int j = 0; j < v; ++j) {
    for (int i = 0; i < u; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

// A Moebius strip: a band of n quads across 2 rows whose ends are glued with a half twist.
TriangleMesh moebius(int n) {
  TriangleMesh m;
  const double pi = std::numbers::pi;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * pi * i / n;
    for (const double w : {-1.0, 1.0}) {
      const double r = 4 + w * std::cos(a / 2);
      m.positions.push_back({r * std::cos(a), r * std::sin(a), w * std::sin(a / 2)});
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto a0 = static_cast<Index>(2 * i);
    const auto a1 = a0 + 1;
    // The last quad joins row (-1, +1) of the end to row (+1, -1) of the start: the twist.
    const Index b0 = i + 1 < n ? a0 + 2 : 1;
    const Index b1 = i + 1 < n ? a0 + 3 : 0;
    m.faces.push_back({a0, b0, b1});
    m.faces.push_back({a0, b1, a1});
  }
  return m;
}

// The InvalidInput message for `mesh`, or "" if it validates.
std::string problem(TriangleMesh mesh, const ValidationOptions& options = {}) {
  try {
    validate_mesh(mesh, "mesh.off", options);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

void expect_problem(const TriangleMesh& mesh, const std::vector<std::string>& fragments) {
  const std::string message = problem(mesh);
  ASSERT_FALSE(message.empty()) << "the mesh validated";
  EXPECT_EQ(message.rfind("mesh.off: ", 0), 0U) << message;
  for (const auto& f : fragments)
    EXPECT_NE(message.find(f), std::string::npos) << message << "\nmissing: " << f;
}

TEST(Validate, ValidMeshesOfSeveralTopologiesPass) {
  for (TriangleMesh mesh : {octahedron(), tetrahedron(), grid(7), torus(12, 7)}) {
    const std::size_t nv = mesh.num_vertices();
    const auto faces = mesh.faces;
    ValidationReport report;
    ASSERT_NO_THROW(report = validate_mesh(mesh, "ok")) << problem(mesh);
    EXPECT_TRUE(report.warnings.empty());
    EXPECT_EQ(report.dropped_vertices, 0U);
    EXPECT_EQ(mesh.num_vertices(), nv);
    EXPECT_EQ(mesh.faces, faces);
  }
  // Two separate closed components, one of them inside out, are each consistent.
  TriangleMesh two = octahedron();
  for (Triangle t : tetrahedron().faces) two.faces.push_back({t[0] + 6, t[2] + 6, t[1] + 6});
  for (const Vec3& p : tetrahedron().positions) two.positions.push_back(p + Vec3{5, 0, 0});
  EXPECT_EQ(problem(two), "");
}

TEST(Validate, EmptyMesh) {
  expect_problem(TriangleMesh{}, {"empty"});
  TriangleMesh points;
  points.positions = {{0, 0, 0}};
  expect_problem(points, {"no faces", "1 vertices"});
}

TEST(Validate, OutOfRangeIndex) {
  TriangleMesh m = tetrahedron();
  m.faces.push_back({0, 1, 7});
  m.faces.push_back({kInvalidIndex, 1, 2});
  expect_problem(m, {"face 4 has a vertex index 7 out of range (mesh has 4 vertices)", "4, 5"});
}

TEST(Validate, PropertySizeMismatch) {
  TriangleMesh m = tetrahedron();
  m.vertex_properties["density"] = {1, 2, 3};
  expect_problem(m, {"'density' has 3 values for 4 vertices"});
}

TEST(Validate, NonFiniteCoordinates) {
  TriangleMesh m = octahedron();
  m.positions[2].y = std::nan("");
  m.positions[4].z = -INFINITY;
  expect_problem(m, {"vertex 2 has a non-finite coordinate (y = nan)", "2, 4"});
  // An unused vertex does not matter: it is dropped.
  TriangleMesh unused = octahedron();
  unused.positions.push_back({std::nan(""), 0, 0});
  EXPECT_EQ(problem(unused), "");
}

TEST(Validate, DegenerateFaces) {
  TriangleMesh repeated = grid(2);
  repeated.faces.push_back({4, 7, 7});
  expect_problem(repeated, {"face 8 (4, 7, 7) is degenerate (a repeated vertex index)"});

  // A collinear triple: vertex 9 lies on the segment 0-1.
  TriangleMesh collinear = tetrahedron();
  collinear.positions.push_back({0.5, 0, 0});
  collinear.faces.push_back({0, 4, 1});
  expect_problem(collinear, {"face 4 (0, 4, 1) is degenerate (zero area)"});

  // Collinear after rounding: points on a line of irrational direction.
  TriangleMesh rounded = tetrahedron();
  const Vec3 d{0.1, std::sqrt(2.0), 1.0 / 3.0};
  rounded.positions.push_back(7.0 * d);
  rounded.positions.push_back(11.0 * d);
  rounded.positions.push_back(29.0 * d);
  rounded.faces.push_back({4, 5, 6});
  expect_problem(rounded, {"face 4 (4, 5, 6) is degenerate (zero area)"});

  // Two distinct vertices at one position.
  TriangleMesh coincident = tetrahedron();
  coincident.positions.push_back({1, 0, 0});
  coincident.faces.push_back({1, 4, 2});
  expect_problem(coincident, {"face 4 (1, 4, 2) is degenerate (zero area)"});
}

TEST(Validate, ThinButRealSliversPass) {
  // A triangle with an angle of 1e-4 degrees (CAD slivers go down to ~0.002 degrees), at several
  // scales and far from the origin.
  for (const double scale : {1e-6, 1.0, 1e6}) {
    for (const double offset : {0.0, 1e3}) {
      const double angle = 1e-4 * std::numbers::pi / 180.0;
      TriangleMesh sliver;
      const Vec3 o{offset, -offset, offset};
      sliver.positions = {o, o + scale * Vec3{1, 0, 0},
                          o + scale * Vec3{std::cos(angle), std::sin(angle), 0}};
      sliver.faces = {{0, 1, 2}};
      EXPECT_EQ(problem(sliver), "") << "scale " << scale << " offset " << offset;
    }
  }
}

TEST(Validate, DuplicateFaces) {
  TriangleMesh same = octahedron();
  same.faces.push_back(same.faces[3]);
  expect_problem(same, {"faces 3 and 8 are duplicates"});
  TriangleMesh reversed = octahedron();
  reversed.faces.push_back({4, 0, 3});  // face 3 with the opposite orientation
  expect_problem(reversed, {"faces 3 and 8 are duplicates"});
}

TEST(Validate, NonManifoldEdge) {
  TriangleMesh fin = tetrahedron();
  fin.positions.push_back({0.5, -1, 0.5});
  fin.faces.push_back({0, 1, 4});
  expect_problem(fin, {"edge (0, 1) is shared by 3 faces (0, 1, 4) (non-manifold)"});
}

TEST(Validate, NonManifoldVertex) {
  // Two tetrahedra sharing only vertex 0.
  TriangleMesh bowtie = tetrahedron();
  bowtie.positions.push_back({-1, 0, 0});
  bowtie.positions.push_back({0, -1, 0});
  bowtie.positions.push_back({0, 0, -1});
  for (const Triangle& t : std::vector<Triangle>{{0, 5, 4}, {0, 4, 6}, {4, 5, 6}, {5, 0, 6}})
    bowtie.faces.push_back(t);
  expect_problem(bowtie, {"vertex 0 is non-manifold (its faces form 2 separate fans)"});

  // Open version: two triangles touching at a corner, and a fan of 3 wedges at one vertex.
  TriangleMesh corner;
  corner.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  corner.faces = {{0, 1, 2}, {0, 3, 4}};
  expect_problem(corner, {"vertex 0 is non-manifold (its faces form 2 separate fans)"});
}

TEST(Validate, InconsistentOrientationCanBeFixedByFlipping) {
  TriangleMesh m = octahedron();
  std::swap(m.faces[5][0], m.faces[5][1]);
  expect_problem(m, {"used twice in the same direction by faces", "inconsistent orientation", "3 such edges",
                     "flipping 1 faces"});
  TriangleMesh g = grid(4);
  for (std::size_t f = 0; f < g.faces.size(); f += 2) std::swap(g.faces[f][1], g.faces[f][2]);
  expect_problem(g, {"inconsistent orientation", "flipping 16 faces"});
}

TEST(Validate, MoebiusStripIsNotOrientable) {
  const TriangleMesh strip = moebius(24);
  expect_problem(strip, {"not orientable"});
  // The same band without the twist (an annulus) is fine.
  TriangleMesh annulus = strip;
  annulus.faces[annulus.faces.size() - 2] = {46, 0, 1};
  annulus.faces[annulus.faces.size() - 1] = {46, 1, 47};
  EXPECT_EQ(problem(annulus), "");
}

TEST(Validate, UnreferencedVerticesAreDroppedAndRemapped) {
  TriangleMesh m = octahedron();
  // Interleave unused vertices: new order u, 0, u, 1, ..., with a property to follow along.
  TriangleMesh spread;
  std::vector<double> density;
  for (std::size_t v = 0; v < 6; ++v) {
    spread.positions.push_back({100.0 + static_cast<double>(v), 0, 0});
    density.push_back(-1.0);
    spread.positions.push_back(m.positions[v]);
    density.push_back(static_cast<double>(v));
  }
  for (const Triangle& t : m.faces) spread.faces.push_back({2 * t[0] + 1, 2 * t[1] + 1, 2 * t[2] + 1});
  spread.vertex_properties["density"] = density;

  TriangleMesh strict = spread;
  EXPECT_NE(problem(strict, {.drop_unreferenced_vertices = false})
                .find("6 vertices are not used by any face: 0, 2, 4, 6, 8, ... (6 in total)"),
            std::string::npos)
      << problem(strict, {.drop_unreferenced_vertices = false});

  const ValidationReport report = validate_mesh(spread, "spread.obj");
  EXPECT_EQ(report.dropped_vertices, 6U);
  ASSERT_EQ(report.warnings.size(), 1U);
  EXPECT_NE(report.warnings[0].find("spread.obj: dropped 6 unreferenced vertices (0, 2, 4, 6, 8, ..."),
            std::string::npos)
      << report.warnings[0];
  EXPECT_EQ(spread.positions, m.positions);
  EXPECT_EQ(spread.faces, m.faces);
  const std::vector<double> expected{0, 1, 2, 3, 4, 5};
  EXPECT_EQ(spread.vertex_properties.at("density"), expected);
}

TEST(Validate, CoincidentVerticesGiveAWarning) {
  // A crack: face 3 uses a copy (4) of vertex 0.
  TriangleMesh crack = tetrahedron();
  crack.positions.push_back(crack.positions[0]);
  crack.faces[3] = {2, 4, 3};
  const ValidationReport report = validate_mesh(crack, "crack.off");
  ASSERT_EQ(report.warnings.size(), 1U);
  EXPECT_NE(report.warnings[0].find("vertices 0 and 4"), std::string::npos) << report.warnings[0];
}

TEST(Validate, LargeMesh) {
  // 2M faces validate (their speed is measured by bench/io_bench, not asserted here).
  TriangleMesh big = torus(1000, 1000);
  const ValidationReport report = validate_mesh(big, "torus");
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_EQ(big.faces.size(), 2000000U);
}

TEST(Validate, AdjacencyIsTheReferenceMeshPairing) {
  // The adjacency validation hands on is what ReferenceMesh::build finds by itself: closed,
  // open (boundary edges) and with an unreferenced vertex dropped (vertices renumbered).
  TriangleMesh with_unused = shapes::open_cylinder(1.0, 2.0, 12, 5);
  with_unused.positions.insert(with_unused.positions.begin(), Vec3{9, 9, 9});
  for (Triangle& t : with_unused.faces)
    for (Index& v : t) ++v;
  for (TriangleMesh mesh : {shapes::icosphere(2), shapes::open_cylinder(1.0, 2.0, 12, 5),
                            shapes::disk_with_holes(2), with_unused}) {
    std::vector<Index> across;
    validate_mesh(mesh, "mesh", {}, across);
    const ReferenceMesh own = ReferenceMesh::build(mesh);
    EXPECT_EQ(across, own.across);
    const ReferenceMesh given = ReferenceMesh::build(mesh, across);
    EXPECT_EQ(given.across, own.across);
    EXPECT_EQ(given.feature, own.feature);
    EXPECT_EQ(given.vertex_face, own.vertex_face);
  }
  EXPECT_EQ(with_unused.positions.size(), shapes::open_cylinder(1.0, 2.0, 12, 5).positions.size() + 1);
}

}  // namespace
}  // namespace isoremesh
