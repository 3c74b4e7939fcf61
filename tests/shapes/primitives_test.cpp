// Closed and open primitives: exact counts, topology (Euler characteristic, boundary loops),
// orientation (signed volume, normals) and the geometry each shape promises.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "isoremesh/errors.h"
#include "isoremesh/shapes.h"
#include "shapes/mesh_checks.h"

namespace isoremesh {
namespace {

using test::analyze;

Vec3 face_normal(const TriangleMesh& mesh, const Triangle& t) {
  const Vec3& p0 = mesh.positions[t[0]];
  return normalized(cross(mesh.positions[t[1]] - p0, mesh.positions[t[2]] - p0));
}

// Interior edges whose faces meet at more than 45°, and the number of such edges at each vertex.
struct Creases {
  std::size_t edges = 0;
  std::map<Index, int> per_vertex;
};

Creases sharp_edges(const TriangleMesh& mesh) {
  std::map<std::pair<Index, Index>, std::size_t> directed;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int i = 0; i < 3; ++i)
      directed[{mesh.faces[f][std::size_t(i)], mesh.faces[f][std::size_t((i + 1) % 3)]}] = f;
  Creases creases;
  for (const auto& [edge, f] : directed) {
    const auto twin = directed.find({edge.second, edge.first});
    if (twin == directed.end() || edge.first > edge.second) continue;
    const double cosine = dot(face_normal(mesh, mesh.faces[f]), face_normal(mesh, mesh.faces[twin->second]));
    if (cosine < std::cos(std::numbers::pi / 4)) {
      ++creases.edges;
      ++creases.per_vertex[edge.first];
      ++creases.per_vertex[edge.second];
    }
  }
  return creases;
}

TEST(Icosphere, CountsTopologyAndRadius) {
  for (int k = 0; k <= 4; ++k) {
    const TriangleMesh mesh = shapes::icosphere(k, 2.5);
    const auto t = analyze(mesh);
    const std::size_t pow4 = std::size_t{1} << (2 * k);
    EXPECT_EQ(mesh.num_vertices(), 10 * pow4 + 2) << "k = " << k;
    EXPECT_EQ(mesh.num_faces(), 20 * pow4) << "k = " << k;
    EXPECT_EQ(t.problem, "") << "k = " << k;
    EXPECT_EQ(t.euler, 2);
    EXPECT_EQ(t.components, 1U);
    EXPECT_EQ(t.boundary_edges, 0U);
    EXPECT_GT(t.min_area, 0.3 * t.mean_area);
    for (const Vec3& p : mesh.positions) EXPECT_NEAR(norm(p), 2.5, 1e-12);
    // Inscribed in the sphere, so its volume is a little smaller.
    const double ball = 4.0 / 3.0 * std::numbers::pi * std::pow(2.5, 3);
    EXPECT_LT(t.signed_volume, ball);
    EXPECT_GT(t.signed_volume, (k >= 3 ? 0.98 : 0.6) * ball) << "k = " << k;
  }
}

TEST(Icosphere, RejectsBadParameters) {
  EXPECT_THROW(shapes::icosphere(-1), InvalidOptions);
  EXPECT_THROW(shapes::icosphere(11), InvalidOptions);
  EXPECT_THROW(shapes::icosphere(2, 0.0), InvalidOptions);
  EXPECT_THROW(shapes::icosphere(2, std::nan("")), InvalidOptions);
}

TEST(UvTorus, GenusOneAndOnTheTorus) {
  const double R = 2.0;
  const double r = 0.5;
  const TriangleMesh mesh = shapes::uv_torus(R, r, 40, 12);
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(mesh.num_vertices(), 40U * 12U);
  EXPECT_EQ(mesh.num_faces(), 2U * 40U * 12U);
  EXPECT_EQ(t.euler, 0);
  EXPECT_EQ(t.genus(), 1);
  EXPECT_EQ(t.boundary_edges, 0U);
  for (const Vec3& p : mesh.positions) {
    const double rho = std::hypot(p.x, p.y);
    EXPECT_NEAR(std::hypot(rho - R, p.z), r, 1e-12);
  }
  // Inscribed polygons in both directions (12 around the tube) make it a little smaller.
  const double solid = 2 * std::numbers::pi * std::numbers::pi * R * r * r;
  EXPECT_LT(t.signed_volume, solid);
  EXPECT_GT(t.signed_volume, 0.93 * solid);
  EXPECT_THROW(shapes::uv_torus(1.0, 1.0, 10, 10), InvalidOptions);
  EXPECT_THROW(shapes::uv_torus(1.0, 0.5, 2, 10), InvalidOptions);
}

TEST(OpenCylinder, TwoBoundaryLoopsNormalsOutwards) {
  const TriangleMesh mesh = shapes::open_cylinder(0.5, 3.0, 24, 5);
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(mesh.num_vertices(), 24U * 6U);
  EXPECT_EQ(mesh.num_faces(), 2U * 24U * 5U);
  EXPECT_EQ(t.boundary_loops, 2U);
  EXPECT_EQ(t.boundary_edges, 2U * 24U);
  EXPECT_EQ(t.euler, 0);
  EXPECT_EQ(t.genus(), 0);
  for (const Triangle& f : mesh.faces) {
    const Vec3 centroid = (mesh.positions[f[0]] + mesh.positions[f[1]] + mesh.positions[f[2]]) / 3.0;
    EXPECT_GT(dot(face_normal(mesh, f), Vec3{centroid.x, centroid.y, 0.0}), 0.0);
  }
  for (const Vec3& p : mesh.positions) {
    EXPECT_NEAR(std::hypot(p.x, p.y), 0.5, 1e-12);
    EXPECT_LE(std::abs(p.z), 1.5 + 1e-12);
  }
  EXPECT_THROW(shapes::open_cylinder(1.0, 1.0, 2, 1), InvalidOptions);
  EXPECT_THROW(shapes::open_cylinder(1.0, 1.0, 8, 0), InvalidOptions);
  EXPECT_THROW(shapes::open_cylinder(-1.0, 1.0, 8, 1), InvalidOptions);
}

TEST(CappedCylinder, ClosedWithTwoCircularCreases) {
  for (int cap_rings : {0, 1, 4}) {
    const int segments = 32;
    const TriangleMesh mesh = shapes::capped_cylinder(1.0, 2.0, segments, 3, cap_rings);
    const auto t = analyze(mesh);
    EXPECT_EQ(t.problem, "") << "cap_rings = " << cap_rings;
    EXPECT_EQ(t.euler, 2);
    EXPECT_EQ(t.components, 1U);
    EXPECT_EQ(t.boundary_edges, 0U);
    // The inscribed 32-gon prism has volume 2·(32/2)·sin(2π/32).
    EXPECT_NEAR(t.signed_volume, 2.0 * 16.0 * std::sin(2 * std::numbers::pi / 32), 1e-9);
    const Creases creases = sharp_edges(mesh);
    EXPECT_EQ(creases.edges, 2U * segments) << "cap_rings = " << cap_rings;
    for (const auto& [v, count] : creases.per_vertex) {
      EXPECT_EQ(count, 2);
      EXPECT_NEAR(std::abs(mesh.positions[v].z), 1.0, 1e-12);
    }
  }
}

TEST(Cube, CountsCornersAndCreases) {
  for (int n : {1, 2, 5}) {
    const TriangleMesh mesh = shapes::cube(n);
    const auto t = analyze(mesh);
    const auto nn = static_cast<std::size_t>(n * n);
    EXPECT_EQ(t.problem, "") << "n = " << n;
    EXPECT_EQ(mesh.num_vertices(), 6 * nn + 2);
    EXPECT_EQ(mesh.num_faces(), 12 * nn);
    EXPECT_EQ(t.euler, 2);
    EXPECT_NEAR(t.signed_volume, 8.0, 1e-12);
    for (const Vec3& p : mesh.positions)
      EXPECT_DOUBLE_EQ(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}), 1.0);
    const Creases creases = sharp_edges(mesh);
    EXPECT_EQ(creases.edges, 12U * static_cast<std::size_t>(n));
    int corners = 0;
    for (const auto& [v, count] : creases.per_vertex) {
      EXPECT_TRUE(count == 2 || count == 3);
      corners += count == 3 ? 1 : 0;
    }
    EXPECT_EQ(corners, 8);
  }
  EXPECT_THROW(shapes::cube(0), InvalidOptions);
}

TEST(Concatenate, TwoComponents) {
  const TriangleMesh mesh = shapes::two_components();
  const auto t = analyze(mesh);
  EXPECT_EQ(t.problem, "");
  EXPECT_EQ(t.components, 2U);
  EXPECT_EQ(t.euler, 2 + 0);  // a sphere and a torus
  EXPECT_EQ(mesh.num_vertices(), 642U + 48U * 16U);
  EXPECT_GT(t.signed_volume, 0.0);
}

TEST(Concatenate, ShiftsIndicesAndJoinsProperties) {
  TriangleMesh a = shapes::icosphere(0);
  TriangleMesh b = shapes::cube(1);
  a.vertex_properties["density"].assign(a.num_vertices(), 1.0);
  b.vertex_properties["density"].assign(b.num_vertices(), 2.0);
  const TriangleMesh c = shapes::concatenate(a, b);
  ASSERT_EQ(c.num_vertices(), a.num_vertices() + b.num_vertices());
  ASSERT_EQ(c.num_faces(), a.num_faces() + b.num_faces());
  for (std::size_t f = 0; f < b.num_faces(); ++f)
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(c.positions[c.faces[a.num_faces() + f][std::size_t(i)]],
                b.positions[b.faces[f][std::size_t(i)]]);
  const auto& density = c.vertex_properties.at("density");
  ASSERT_EQ(density.size(), c.num_vertices());
  EXPECT_EQ(density.front(), 1.0);
  EXPECT_EQ(density.back(), 2.0);
  b.vertex_properties.clear();
  EXPECT_THROW(shapes::concatenate(a, b), InvalidInput);
}

}  // namespace
}  // namespace isoremesh
