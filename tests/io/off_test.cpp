// OFF reading and writing: bit-exact round trip, single precision, the header variants
// (COFF/NOFF/nOFF, counts on the keyword line, no keyword), comments and colours, polygons, and
// malformed or lying headers.
#include <gtest/gtest.h>

#include <string>

#include "io/io_test_support.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"

namespace isoremesh {
namespace {

using test::TempDir;

TriangleMesh parse(const std::string& text, const ReadOptions& options = {}) {
  return read_mesh_from_memory(text, MeshFormat::off, "test.off", options);
}

void expect_parse_error(const std::string& text, const std::vector<std::string>& fragments) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text.substr(0, 300);
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("test.off", 0), 0U) << what;
    for (const auto& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what << "\nmissing: " << f;
  }
}

TEST(Off, DoubleRoundTripIsBitExact) {
  TempDir dir;
  const TriangleMesh original = test::awkward_grid(10, 11);
  write_mesh(dir / "grid.off", original);
  const TriangleMesh back = read_mesh(dir / "grid.off");
  EXPECT_TRUE(test::bit_identical(original.positions, back.positions));
  EXPECT_EQ(original.faces, back.faces);
  EXPECT_TRUE(back.vertex_properties.empty());  // OFF has no place for them
  // No more than 17 significant digits are ever needed.
  const std::string text = test::read_bytes(dir / "grid.off");
  EXPECT_EQ(text.rfind("OFF\n121 200 0\n", 0), 0U);
  EXPECT_NE(text.find(" 0.1\n"), std::string::npos);  // shortest form, not 0.10000000000000001
}

TEST(Off, SinglePrecisionWritesNearestFloats) {
  TempDir dir;
  TriangleMesh original = test::awkward_grid(5, 12);
  original.positions[2].z = 3e38;
  original.positions[4].z = -1e-38;
  write_mesh(dir / "grid.off", original, {.single_precision = true});
  const TriangleMesh back = read_mesh(dir / "grid.off");
  ASSERT_EQ(back.num_vertices(), original.num_vertices());
  std::size_t changed = 0;
  for (std::size_t v = 0; v < back.num_vertices(); ++v) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(static_cast<float>(back.positions[v][k]), static_cast<float>(original.positions[v][k]));
      changed += back.positions[v][k] != original.positions[v][k] ? 1U : 0U;
    }
  }
  EXPECT_GT(changed, back.num_vertices());  // the 53-bit mantissas really were shortened
  write_mesh(dir / "double.off", original);
  EXPECT_LT(std::filesystem::file_size(dir / "grid.off"), std::filesystem::file_size(dir / "double.off"));
}

TEST(Off, HeaderVariantsCommentsAndColours) {
  const std::string coff =
      "# leading comment\n\nCOFF\n# counts follow\n4 2 5\n"
      "0 0 0 255 0 0 255\n1 0 0 0 255 0 255 # red\n\n1 1 0 0 0 255 255\n0 1 0 1 1 1 1\n"
      "3 0 1 2 0.5 0.5 0.5 1\n# a comment between faces\n3\t0 2 3\n";
  const TriangleMesh m = parse(coff);
  ASSERT_EQ(m.num_vertices(), 4U);
  EXPECT_EQ(m.positions[2], (Vec3{1, 1, 0}));
  ASSERT_EQ(m.num_faces(), 2U);
  EXPECT_EQ(m.faces[1], (Triangle{0, 2, 3}));

  const TriangleMesh n = parse("NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n");
  EXPECT_EQ(n.num_vertices(), 3U);
  EXPECT_EQ(n.faces.at(0), (Triangle{0, 1, 2}));
  const TriangleMesh dim = parse("nOFF\n3\n3 1 0\n0 0 0\n1e0 0 0\n0 +1 0\n3 0 1 2\n");
  EXPECT_EQ(dim.positions[2], (Vec3{0, 1, 0}));
  const TriangleMesh bare =
      parse("3 1\n0 0 0\n1 0 0\n0 1 0\n3 2 1 0");  // no keyword, no edge count, no final newline
  EXPECT_EQ(bare.faces.at(0), (Triangle{2, 1, 0}));
  const TriangleMesh empty = parse("OFF\n0 0 0\n");
  EXPECT_EQ(empty.num_vertices(), 0U);
  EXPECT_EQ(empty.num_faces(), 0U);
}

TEST(Off, NanAndInfAreReadForValidationToReport) {
  const TriangleMesh m = parse("OFF\n3 1 0\nnan 0 0\n1 inf 0\n0 1 -inf\n3 0 1 2\n");
  EXPECT_TRUE(std::isnan(m.positions[0].x));
  EXPECT_TRUE(std::isinf(m.positions[1].y));
  EXPECT_LT(m.positions[2].z, 0.0);
}

TEST(Off, PolygonsAreRejectedUnlessTriangulated) {
  const std::string text = "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 2 0\n3 0 1 2\n5 0 1 2 4 3\n";
  expect_parse_error(text, {"test.off:9:", "face 1 has 5 sides", "triangulat"});
  const TriangleMesh m = parse(text, {.triangulate_polygons = true});
  ASSERT_EQ(m.num_faces(), 4U);  // 1 + (5 - 2)
  EXPECT_EQ(m.faces[1], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.faces[2], (Triangle{0, 2, 4}));
  EXPECT_EQ(m.faces[3], (Triangle{0, 4, 3}));
}

TEST(Off, MalformedFilesNameTheLineAndElement) {
  expect_parse_error("   \n# only a comment\n", {"no OFF header"});
  expect_parse_error("4OFF\n1 0 0\n0 0 0 0\n", {"4D"});
  expect_parse_error("OFF BINARY\n", {"binary OFF"});
  expect_parse_error("XOFF\n", {"XOFF"});
  expect_parse_error("OFF\nthree 1 0\n", {"test.off:2:", "vertex count"});
  expect_parse_error("OFF\n3\n", {"face count"});
  expect_parse_error("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
                     {"test.off:4:", "vertex 1", "3 coordinates"});
  expect_parse_error("OFF\n3 1 0\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n", {"vertex 1"});
  expect_parse_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
                     {"test.off:6:", "negative vertex index -1"});
  expect_parse_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", {"face 0", "line ends after 2 of 3"});
  expect_parse_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99999999999\n", {"32-bit"});
  expect_parse_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", {"face 0 has 2 vertices"});
  expect_parse_error("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"test.off:7:", "after 1 of 2 faces"});
  expect_parse_error("OFF\n30 20 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                     {"test.off:2:", "header claims 30 vertices"});
  // Counts that fit the file size but are not there: truncation is reported, not a crash.
  expect_parse_error("OFF\n4 1 0\n0 0 0\n1 0 0\n" + std::string(40, ' '), {"after 2 of 4 vertices"});
  // Too few vertex lines: the first face line is read as a vertex, then the faces are missing.
  expect_parse_error("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"after 0 of 1 faces"});
  expect_parse_error("OFF\n3 3 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" + std::string(40, '\n'),
                     {"after 1 of 3 faces"});
  expect_parse_error("OFF\n353535235358 6 0\n0 0 0\n", {"353535235358", "truncated"});
  expect_parse_error("OFF\n3 1 0\n0 0 1e999\n1 0 0\n0 1 0\n3 0 1 2\n", {"out of the range"});
}

}  // namespace
}  // namespace isoremesh
