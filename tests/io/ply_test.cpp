// PLY reading and writing: bit-exact double round trips (binary and ASCII), single precision,
// big- and little-endian files with mixed property types built byte by byte, skipped elements
// and properties, polygons, and malformed headers and data.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>

#include "io/io_test_support.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"

namespace isoremesh {
namespace {

using test::TempDir;

template <class T>
void append(std::string& bytes, T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  }
  bytes.append(raw, sizeof(T));
}

// A square pyramid: 5 vertices with float x, y, z, a double "quality" and an int "label", a
// skipped list property; 6 faces (the base as a quad unless split) with a uchar count, int
// indices and a skipped "flags" byte; an "edge" element between them that must be skipped.
std::string pyramid_ply(bool big_endian, bool quad_base) {
  const float xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1}};
  std::string bytes = "ply\n";
  bytes += big_endian ? "format binary_big_endian 1.0\n" : "format binary_little_endian 1.0\n";
  bytes +=
      "comment made by ply_test\n"
      "element vertex 5\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property double quality\n"
      "property list uchar float texture_patch\n"
      "property int label\n"
      "element edge 2\n"
      "property int vertex1\nproperty int vertex2\n";
  bytes += fmt::format("element face {}\n", quad_base ? 5 : 6);
  bytes += "property list uchar int vertex_indices\nproperty uchar flags\nend_header\n";
  for (int v = 0; v < 5; ++v) {
    for (int k = 0; k < 3; ++k) append(bytes, xyz[v][k], big_endian);
    append(bytes, 0.25 * v + 1e-17, big_endian);
    append(bytes, static_cast<std::uint8_t>(v % 3), big_endian);  // list of v % 3 floats
    for (int k = 0; k < v % 3; ++k) append(bytes, 9.5f, big_endian);
    append(bytes, static_cast<std::int32_t>(-v), big_endian);
  }
  for (int e = 0; e < 2; ++e) {
    append(bytes, std::int32_t{e}, big_endian);
    append(bytes, std::int32_t{e + 1}, big_endian);
  }
  const std::vector<std::vector<std::int32_t>> faces = [&] {
    std::vector<std::vector<std::int32_t>> f = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
    if (quad_base) {
      f.push_back({0, 3, 2, 1});
    } else {
      f.push_back({0, 3, 2});
      f.push_back({0, 2, 1});
    }
    return f;
  }();
  for (const auto& face : faces) {
    append(bytes, static_cast<std::uint8_t>(face.size()), big_endian);
    for (const std::int32_t i : face) append(bytes, i, big_endian);
    append(bytes, std::uint8_t{7}, big_endian);
  }
  return bytes;
}

void expect_pyramid(const TriangleMesh& m) {
  ASSERT_EQ(m.num_vertices(), 5U);
  ASSERT_EQ(m.num_faces(), 6U);
  EXPECT_EQ(m.positions[4], (Vec3{0.5, 0.5, 1.0}));
  EXPECT_EQ(m.positions[2], (Vec3{1, 1, 0}));
  ASSERT_EQ(m.vertex_properties.size(), 2U);  // quality and label; the list is skipped
  const auto& quality = m.vertex_properties.at("quality");
  const auto& label = m.vertex_properties.at("label");
  for (int v = 0; v < 5; ++v) {
    EXPECT_EQ(quality[static_cast<std::size_t>(v)], 0.25 * v + 1e-17);
    EXPECT_EQ(label[static_cast<std::size_t>(v)], -v);
  }
  EXPECT_EQ(m.faces[1], (Triangle{1, 2, 4}));
  EXPECT_EQ(m.faces[4], (Triangle{0, 3, 2}));
  EXPECT_EQ(m.faces[5], (Triangle{0, 2, 1}));
}

TEST(Ply, ReadsBigAndLittleEndianWithMixedTypesAndSkippedData) {
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    expect_pyramid(read_mesh_from_memory(pyramid_ply(big, false), MeshFormat::ply, "pyramid.ply"));
  }
}

TEST(Ply, BigAndLittleEndianFilesOnDiskGiveTheSameMesh) {
  TempDir dir;
  test::write_bytes(dir / "le.ply", pyramid_ply(false, false));
  test::write_bytes(dir / "be.PLY", pyramid_ply(true, false));
  const TriangleMesh le = read_mesh(dir / "le.ply");
  const TriangleMesh be = read_mesh(dir / "be.PLY");
  EXPECT_EQ(le.positions, be.positions);
  EXPECT_EQ(le.faces, be.faces);
  EXPECT_EQ(le.vertex_properties, be.vertex_properties);
}

TEST(Ply, QuadIsRejectedUnlessTriangulated) {
  const std::string bytes = pyramid_ply(true, true);
  try {
    read_mesh_from_memory(bytes, MeshFormat::ply, "quad.ply");
    FAIL() << "a quad was accepted";
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("quad.ply"), std::string::npos) << what;
    EXPECT_NE(what.find("face 4 has 4 sides"), std::string::npos) << what;
    EXPECT_NE(what.find("triangulat"), std::string::npos) << what;
  }
  const TriangleMesh m =
      read_mesh_from_memory(bytes, MeshFormat::ply, "quad.ply", {.triangulate_polygons = true});
  expect_pyramid(m);  // the fan of (0 3 2 1) is exactly (0 3 2), (0 2 1)
}

TEST(Ply, BinaryDoubleRoundTripIsBitExact) {
  TempDir dir;
  const TriangleMesh original = test::awkward_grid(12, 1);
  write_mesh(dir / "grid.ply", original);
  const std::string bytes = test::read_bytes(dir / "grid.ply");
  EXPECT_NE(bytes.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(bytes.find("property double x"), std::string::npos);
  EXPECT_NE(bytes.find("property double density"), std::string::npos);
  const TriangleMesh back = read_mesh(dir / "grid.ply");
  EXPECT_TRUE(test::bit_identical(original.positions, back.positions));
  EXPECT_EQ(original.faces, back.faces);
  ASSERT_EQ(back.vertex_properties.count("density"), 1U);
  EXPECT_EQ(
      std::memcmp(original.vertex_properties.at("density").data(),
                  back.vertex_properties.at("density").data(), original.num_vertices() * sizeof(double)),
      0);
}

TEST(Ply, AsciiDoubleRoundTripIsBitExact) {
  TempDir dir;
  const TriangleMesh original = test::awkward_grid(9, 2);
  write_mesh(dir / "grid.ply", original, {.ascii = true});
  const std::string bytes = test::read_bytes(dir / "grid.ply");
  EXPECT_NE(bytes.find("format ascii 1.0"), std::string::npos);
  const TriangleMesh back = read_mesh(dir / "grid.ply");
  EXPECT_TRUE(test::bit_identical(original.positions, back.positions));
  EXPECT_EQ(original.faces, back.faces);
  EXPECT_EQ(original.vertex_properties, back.vertex_properties);
}

TEST(Ply, SinglePrecisionStoresTheNearestFloats) {
  TempDir dir;
  TriangleMesh original = test::awkward_grid(6, 3);
  original.positions[2].z = 1e30;  // keep within float range
  original.positions[4].z = -2e-30;
  for (const bool ascii : {false, true}) {
    SCOPED_TRACE(ascii ? "ascii" : "binary");
    write_mesh(dir / "single.ply", original, {.single_precision = true, .ascii = ascii});
    const std::string bytes = test::read_bytes(dir / "single.ply");
    EXPECT_NE(bytes.find("property float x"), std::string::npos);
    EXPECT_EQ(bytes.find("property double"), std::string::npos);
    const TriangleMesh back = read_mesh(dir / "single.ply");
    ASSERT_EQ(back.num_vertices(), original.num_vertices());
    for (std::size_t v = 0; v < back.num_vertices(); ++v) {
      for (int k = 0; k < 3; ++k) {
        const auto expected = static_cast<float>(original.positions[v][k]);
        // Binary floats are exact; a shortest float decimal reads back to a double that rounds to it.
        EXPECT_EQ(static_cast<float>(back.positions[v][k]), expected);
        if (!ascii) {
          EXPECT_EQ(back.positions[v][k], static_cast<double>(expected));
        }
      }
    }
  }
  if (!std::filesystem::exists(dir / "single.ply")) FAIL();
  // A binary float PLY is 12 bytes per vertex plus 4 per property, against 24 + 8 in double.
  write_mesh(dir / "double.ply", original);
  write_mesh(dir / "float.ply", original, {.single_precision = true});
  const auto nv = original.num_vertices();
  EXPECT_EQ(std::filesystem::file_size(dir / "double.ply") - std::filesystem::file_size(dir / "float.ply"),
            nv * 16 + 4);  // 16 bytes per vertex, and "double" vs "float" in 4 header lines
}

TEST(Ply, AsciiWithCommentsIntCoordinatesAndVertexIndex) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment a comment\r\nobj_info made by hand\r\n"
      "element vertex 4\r\nproperty int x\r\nproperty short y\r\nproperty double z\r\n"
      "element face 2\r\nproperty list char ushort vertex_index\r\nend_header\r\n"
      "0 0 0\r\n2 0 0\r\n2 3 0.5\r\n0 3 +1e-1\r\n"
      "3 0 1 2\r\n3   0 2\t3\r\n";
  const TriangleMesh m = read_mesh_from_memory(text, MeshFormat::ply, "ascii.ply");
  ASSERT_EQ(m.num_vertices(), 4U);
  EXPECT_EQ(m.positions[2], (Vec3{2, 3, 0.5}));
  EXPECT_EQ(m.positions[3], (Vec3{0, 3, 0.1}));
  ASSERT_EQ(m.num_faces(), 2U);
  EXPECT_EQ(m.faces[1], (Triangle{0, 2, 3}));
  EXPECT_TRUE(m.vertex_properties.empty());
}

// Expects a ParseError whose message contains every fragment.
void expect_parse_error(const std::string& bytes, const std::vector<std::string>& fragments) {
  try {
    read_mesh_from_memory(bytes, MeshFormat::ply, "bad.ply");
    ADD_FAILURE() << "no error for:\n" << bytes.substr(0, 300);
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.ply:", 0), 0U) << what;
    for (const auto& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what << "\nmissing: " << f;
  }
}

TEST(Ply, MalformedFilesGiveParseErrorsNamingTheProblem) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\n";
  expect_parse_error("plyx\n", {"not a PLY file"});
  expect_parse_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", {"end_header"});
  expect_parse_error("ply\nelement vertex 0\nend_header\n", {"format"});
  expect_parse_error("ply\nformat binary_middle_endian 1.0\nend_header\n", {"binary_middle_endian"});
  expect_parse_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float64x x\nend_header\n",
                     {"float64x"});
  expect_parse_error(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
      {"x, y, z"});
  expect_parse_error("ply\nformat ascii 1.0\nproperty float x\n", {"before any element"});
  expect_parse_error(head + "element face 1\nproperty list uchar float vertex_indices\nend_header\n",
                     {"integers"});
  expect_parse_error(head + "element face 1\nproperty int foo\nend_header\n", {"vertex_indices"});
  // Counts the data cannot hold are refused before anything is allocated.
  expect_parse_error(head +
                         "element face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n" +
                         std::string(36, '\0'),
                     {"1000000000000", "truncated"});
  expect_parse_error(
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n",
      {"4000000000000"});
  // Truncated data.
  expect_parse_error(head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" +
                         std::string(36, '\0') + "\3" + std::string(4, '\0'),
                     {"face 0", "truncated"});
  std::string data(36, '\0');
  data += '\3';
  for (const std::int32_t i : {0, -1, 2}) data.append(reinterpret_cast<const char*>(&i), 4);
  expect_parse_error(head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + data,
                     {"negative vertex index -1"});
  {  // a triangle's index beyond the 32-bit range, reported after its three indices were read
    const std::string header = head + "element face 1\nproperty list uchar uint vertex_indices\nend_header\n";
    std::string triangle(36, '\0');
    triangle += '\3';
    for (const std::uint32_t i : {0U, 1U, 0xffffffffU}) triangle.append(reinterpret_cast<const char*>(&i), 4);
    expect_parse_error(header + triangle, {"face 0 has a vertex index 4294967295 beyond the 32-bit range",
                                           "(at byte " + std::to_string(header.size() + 36 + 1 + 12) + ")"});
  }
  expect_parse_error(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
      {"truncated"});
  expect_parse_error(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n1 zero 0\n0 1 0\n",
      {"bad.ply:9:", "vertex 1", "'y'"});
  expect_parse_error(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
      {"face 0 has 2 vertices"});
}

TEST(Ply, VerticesOnlyAndUnknownElementsAreAccepted) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement material 2\nproperty list uchar uchar name\n"
      "element vertex 1\nproperty double x\nproperty double y\nproperty double z\nend_header\n"
      "3 1 2 3\n0\n1.5 2.5 -3.5\n";
  const TriangleMesh m = read_mesh_from_memory(text, MeshFormat::ply, "points.ply");
  ASSERT_EQ(m.num_vertices(), 1U);
  EXPECT_EQ(m.positions[0], (Vec3{1.5, 2.5, -3.5}));
  EXPECT_EQ(m.num_faces(), 0U);
}

TEST(Ply, WriterRejectsUnwritableProperties) {
  TempDir dir;
  TriangleMesh m = test::octahedron();
  m.vertex_properties["two words"] = std::vector<double>(6, 1.0);
  EXPECT_THROW(write_mesh(dir / "a.ply", m), InvalidInput);
  m.vertex_properties.clear();
  m.vertex_properties["short"] = std::vector<double>(5, 1.0);
  EXPECT_THROW(write_mesh(dir / "a.ply", m), InvalidInput);
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
}  // namespace isoremesh
