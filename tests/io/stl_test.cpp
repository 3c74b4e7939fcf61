// STL reading and writing: binary and ASCII round trips, welding of identical corner positions
// into a closed mesh (and of -0 with +0, but never of merely close positions), binary files whose
// header starts with "solid", polygons in ASCII loops, and truncated or foreign files.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <string>

#include "io/io_test_support.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"
#include "isoremesh/validate.h"

namespace isoremesh {
namespace {

using test::TempDir;

// Same triangles, same corner positions: the vertex numbering may differ, so compare faces as
// position triples.
void expect_same_surface(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.num_faces(), b.num_faces());
  for (std::size_t f = 0; f < a.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.positions[a.faces[f][k]], b.positions[b.faces[f][k]]) << "face " << f << " corner " << k;
    }
  }
}

TEST(Stl, BinaryRoundTripWeldsIntoTheClosedMesh) {
  TempDir dir;
  for (const TriangleMesh& original : {test::octahedron(), test::cube()}) {
    write_mesh(dir / "m.stl", original);
    EXPECT_EQ(std::filesystem::file_size(dir / "m.stl"), 84 + 50 * original.num_faces());
    TriangleMesh back = read_mesh(dir / "m.stl");
    EXPECT_EQ(back.num_vertices(), original.num_vertices());  // welded, not 3 per face
    expect_same_surface(original, back);
    // Closed, manifold and consistently oriented after welding: validation finds nothing.
    const ValidationReport report = validate_mesh(back, "m.stl");
    EXPECT_TRUE(report.warnings.empty());
  }
}

TEST(Stl, AsciiRoundTripIsExactInDoublePrecision) {
  TempDir dir;
  TriangleMesh original = test::octahedron();
  for (Vec3& p : original.positions) p = p * (1.0 / 3.0) + Vec3{0.1, -1e-9, 12345.678901234567};
  write_mesh(dir / "m.stl", original, {.ascii = true});
  const std::string text = test::read_bytes(dir / "m.stl");
  EXPECT_EQ(text.rfind("solid ", 0), 0U);
  EXPECT_NE(text.find("facet normal"), std::string::npos);
  const TriangleMesh back = read_mesh(dir / "m.stl");
  EXPECT_EQ(back.num_vertices(), 6U);
  expect_same_surface(original, back);

  write_mesh(dir / "single.stl", original, {.single_precision = true, .ascii = true});
  const TriangleMesh single = read_mesh(dir / "single.stl");
  EXPECT_EQ(single.num_vertices(), 6U);
  for (std::size_t f = 0; f < single.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = single.positions[single.faces[f][k]];
      const Vec3& q = original.positions[original.faces[f][k]];
      EXPECT_EQ(static_cast<float>(p.x), static_cast<float>(q.x));
      EXPECT_EQ(static_cast<float>(p.z), static_cast<float>(q.z));
    }
  }
}

TEST(Stl, BinaryIsFloatByNature) {
  TempDir dir;
  TriangleMesh original = test::cube();
  for (Vec3& p : original.positions) p = p * 0.1;
  write_mesh(dir / "m.stl", original);
  const TriangleMesh back = read_mesh(dir / "m.stl");
  for (std::size_t f = 0; f < back.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = back.positions[back.faces[f][k]];
      const Vec3& q = original.positions[original.faces[f][k]];
      EXPECT_EQ(p.y, static_cast<double>(static_cast<float>(q.y)));
    }
  }
}

std::string binary_stl(const std::vector<std::array<std::array<float, 3>, 3>>& facets, const char* header) {
  std::string bytes(80, '\0');
  std::memcpy(bytes.data(), header, std::strlen(header));
  const auto count = static_cast<std::uint32_t>(facets.size());
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& facet : facets) {
    const float normal[3] = {0, 0, 1};
    bytes.append(reinterpret_cast<const char*>(normal), 12);
    for (const auto& corner : facet) bytes.append(reinterpret_cast<const char*>(corner.data()), 12);
    bytes.append(2, '\0');
  }
  return bytes;
}

TEST(Stl, WeldsExactlyEqualPositionsOnly) {
  const float close = std::nextafter(1.0f, 2.0f);
  const std::string bytes = binary_stl({{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
                                        {{{1, 0, 0}, {1, 1, 0}, {0, 1, 0}}},
                                        {{{-0.0f, 0, 0}, {0, 1, 0}, {0, 0, 1}}},   // -0 welds with +0
                                        {{{close, 0, 0}, {1, 1, 0}, {1, 0, 1}}}},  // 1 ulp away: no weld
                                       "solid but really binary");
  const TriangleMesh m = read_mesh_from_memory(bytes, MeshFormat::stl, "weld.stl");
  ASSERT_EQ(m.num_faces(), 4U);
  EXPECT_EQ(m.num_vertices(), 7U);  // 0, (1,0,0), (0,1,0), (1,1,0), (0,0,1), (close,0,0), (1,0,1)
  EXPECT_EQ(m.faces[2][0], m.faces[0][0]);
  EXPECT_EQ(m.faces[1][0], m.faces[0][1]);
  EXPECT_NE(m.faces[3][0], m.faces[0][1]);
}

TEST(Stl, AsciiWithSeveralSolidsUppercaseAndPolygons) {
  const std::string text =
      "solid first part\n"
      "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      vertex 1 1 0\n"
      "    endloop\n  endfacet\n"
      "endsolid first part\n"
      "SOLID second\nFACET NORMAL 0 0 1 OUTER LOOP VERTEX 0 0 0 VERTEX 1 1 0 VERTEX 0 1 0 VERTEX -1 0.5 0 "
      "ENDLOOP ENDFACET\nENDSOLID second\n";
  try {
    read_mesh_from_memory(text, MeshFormat::stl, "poly.stl");
    FAIL() << "a polygon was accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("face 1 has 4 sides"), std::string::npos) << e.what();
  }
  const TriangleMesh m =
      read_mesh_from_memory(text, MeshFormat::stl, "poly.stl", {.triangulate_polygons = true});
  ASSERT_EQ(m.num_faces(), 3U);
  EXPECT_EQ(m.num_vertices(), 5U);
  EXPECT_EQ(m.positions[m.faces[2][2]], (Vec3{-1, 0.5, 0}));
}

void expect_parse_error(const std::string& bytes, const std::string& fragment) {
  try {
    read_mesh_from_memory(bytes, MeshFormat::stl, "bad.stl");
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("bad.stl", 0), 0U) << e.what();
  }
}

TEST(Stl, MalformedFiles) {
  std::string binary =
      binary_stl({{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {{{1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}}, "");
  expect_parse_error(binary.substr(0, binary.size() - 1), "truncated");
  expect_parse_error(std::string(83, 'x'), "not an STL file");
  expect_parse_error(
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\nendloop\nendfacet\nendsolid\n",
      "bad.stl:5:");
  expect_parse_error(
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n",
      "endfacet");
  expect_parse_error(
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n",
      "facet 0 has 2 vertices");
  expect_parse_error(
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
      "endfacet\n",
      "no 'endsolid'");
}

}  // namespace
}  // namespace isoremesh
