// OBJ reading and writing: bit-exact round trip, single precision, corner syntaxes
// (i, i/t, i//n, i/t/n), negative (relative) indices, ignored statements, polygons, errors.
#include <gtest/gtest.h>

#include <string>

#include "io/io_test_support.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"

namespace isoremesh {
namespace {

using test::TempDir;

TriangleMesh parse(const std::string& text, const ReadOptions& options = {}) {
  return read_mesh_from_memory(text, MeshFormat::obj, "test.obj", options);
}

void expect_parse_error(const std::string& text, const std::vector<std::string>& fragments) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("test.obj:", 0), 0U) << what;
    for (const auto& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what << "\nmissing: " << f;
  }
}

TEST(Obj, DoubleRoundTripIsBitExact) {
  TempDir dir;
  const TriangleMesh original = test::awkward_grid(11, 21);
  write_mesh(dir / "grid.obj", original);
  const TriangleMesh back = read_mesh(dir / "grid.obj");
  EXPECT_TRUE(test::bit_identical(original.positions, back.positions));
  EXPECT_EQ(original.faces, back.faces);
}

TEST(Obj, SinglePrecisionWritesNearestFloats) {
  TempDir dir;
  const TriangleMesh original = test::cube();
  TriangleMesh shifted = original;
  for (Vec3& p : shifted.positions) p += Vec3{0.1, 1.0 / 3.0, 1e-7};
  write_mesh(dir / "cube.obj", shifted, {.single_precision = true});
  const TriangleMesh back = read_mesh(dir / "cube.obj");
  ASSERT_EQ(back.num_vertices(), 8U);
  for (std::size_t v = 0; v < 8; ++v) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(static_cast<float>(back.positions[v][k]), static_cast<float>(shifted.positions[v][k]));
    }
  }
  EXPECT_NE(back.positions[0].y, shifted.positions[0].y);  // 1/3 has no 9-digit decimal form
  EXPECT_EQ(back.faces, original.faces);
}

TEST(Obj, CornerSyntaxesRelativeIndicesAndIgnoredStatements) {
  const std::string text =
      "# comment\nmtllib x.mtl\no object\ng group\ns 1\nusemtl m\n"
      "v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\r\nvt 0 0\nvt 1 0\nvn 0 0 1\n"
      "f 1 2 3\n"
      "v 0 1 0\n"
      "f 1/1 3/2 4/1\n"
      "f 1//1 2//1 4//1 # trailing comment\n"
      "f -4/-2/-1 -2/-1/-1 -1/-1/-1\n"  // relative: 1, 3, 4
      "l 1 2\np 3\n"
      "  f\t2/1/1   3/1/1 -1/1/1  \n";
  const TriangleMesh m = parse(text);
  ASSERT_EQ(m.num_vertices(), 4U);
  EXPECT_EQ(m.positions[1], (Vec3{1, 0, 0}));
  EXPECT_EQ(m.positions[2], (Vec3{1, 1, 0}));
  ASSERT_EQ(m.num_faces(), 5U);
  EXPECT_EQ(m.faces[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.faces[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(m.faces[2], (Triangle{0, 1, 3}));
  EXPECT_EQ(m.faces[3], (Triangle{0, 2, 3}));
  EXPECT_EQ(m.faces[4], (Triangle{1, 2, 3}));
}

TEST(Obj, RelativeIndicesCountFromTheVerticesDefinedSoFar) {
  // The same triangle twice, once before and once after more vertices: -1 means different things.
  const TriangleMesh m = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -3 -2\nf -3 -2 -1\n");
  ASSERT_EQ(m.num_faces(), 3U);
  EXPECT_EQ(m.faces[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.faces[1], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.faces[2], (Triangle{1, 2, 3}));
}

TEST(Obj, QuadsAreRejectedUnlessTriangulated) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  expect_parse_error(text, {"test.obj:5:", "face 0 has 4 sides", "triangulat"});
  const TriangleMesh m = parse(text, {.triangulate_polygons = true});
  ASSERT_EQ(m.num_faces(), 2U);
  EXPECT_EQ(m.faces[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.faces[1], (Triangle{0, 2, 3}));
}

TEST(Obj, IndicesBeyondTheVerticesAreLeftForValidation) {
  const TriangleMesh m = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  EXPECT_EQ(m.faces.at(0)[2], 8U);
}

TEST(Obj, MalformedLinesNameTheLine) {
  expect_parse_error("v 0 0 0\nv 1 0\n", {"test.obj:2:", "vertex 1"});
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", {"test.obj:4:", "index 0"});
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", {"relative vertex index -4", "3 defined"});
  expect_parse_error("v 0 0 0\nv 1 0 0\nf 1 2\n", {"face 0 has 2 vertices"});
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", {"expected a vertex index"});
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3.5\n", {"expected a vertex index"});
}

}  // namespace
}  // namespace isoremesh
