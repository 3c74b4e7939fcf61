// The shared mesh corpus (../shared/meshes): every good mesh reads and validates with the counts
// of MANIFEST.md, and every file in bad/ fails with the expected exception type and a message
// that names the file and the offending element. Skipped when the corpus is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "isoremesh/errors.h"
#include "isoremesh/io.h"
#include "isoremesh/validate.h"

namespace isoremesh {
namespace {

const std::filesystem::path kMeshes = std::filesystem::path(ISOREMESH_SHARED_DIR) / "meshes";

struct GoodMesh {
  const char* file;
  std::size_t vertices;
  std::size_t faces;
};

// V and F from MANIFEST.md.
const GoodMesh kGood[] = {
    {"horse.ply", 48485, 96966},
    {"fandisk.obj", 6475, 12946},
    {"igea.off", 8268, 16532},
    {"igea_full_134k.ply", 134345, 268686},
    {"mannequin.off", 11703, 23402},
    {"nefertiti.obj", 49971, 99938},
    {"nefertiti_x25_1.25M.ply", 1249227, 2498450},
    {"fertility.off", 4494, 9000},
    {"camelhead.off", 11381, 22704},
    {"cylinder_open.off", 400, 720},
    {"bones.off", 2154, 4204},
    {"couplingdown.off", 1841, 3714},
    {"openscad_logo.off", 4052, 8120},
};

TEST(Corpus, GoodMeshesReadAndValidate) {
  if (!std::filesystem::exists(kMeshes)) GTEST_SKIP() << "no corpus at " << kMeshes;
  int tested = 0;
  for (const GoodMesh& good : kGood) {
    const auto path = kMeshes / good.file;
    if (!std::filesystem::exists(path)) continue;
    SCOPED_TRACE(good.file);
    TriangleMesh mesh = read_mesh(path);
    EXPECT_EQ(mesh.num_vertices(), good.vertices);
    EXPECT_EQ(mesh.num_faces(), good.faces);
    ValidationReport report;
    EXPECT_NO_THROW(report = validate_mesh(mesh, good.file));
    EXPECT_EQ(report.dropped_vertices, 0U);
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "none of the corpus meshes is present";
}

TEST(Corpus, HorseKeepsItsNormalsAsVertexProperties) {
  const auto path = kMeshes / "horse.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP();
  const TriangleMesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.vertex_properties.size(), 3U);
  const auto& nx = mesh.vertex_properties.at("nx");
  const auto& ny = mesh.vertex_properties.at("ny");
  const auto& nz = mesh.vertex_properties.at("nz");
  // The stored normals (not unit length in this file) agree with the area-weighted normals of
  // the faces around each vertex: the properties were read into the right vertices.
  std::vector<Vec3> face_normals(mesh.num_vertices());
  for (const Triangle& t : mesh.faces) {
    const Vec3 n =
        cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (const Index v : t) face_normals[v] += n;
  }
  std::size_t agreeing = 0;
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
    const Vec3 stored{nx[v], ny[v], nz[v]};
    agreeing += dot(normalized(stored), normalized(face_normals[v])) > 0.9 ? 1U : 0U;
  }
  EXPECT_GT(static_cast<double>(agreeing), 0.95 * static_cast<double>(mesh.num_vertices()));
}

enum class Expect { parse_error, invalid_input, valid };

struct BadMesh {
  const char* file;
  Expect expect;
  std::vector<std::string> fragments;  // in the message (or in the warnings of a valid mesh)
};

const std::vector<BadMesh>& bad_meshes() {
  static const std::vector<BadMesh> list = {
      {"empty.off", Expect::parse_error, {"empty"}},
      {"header_only.off", Expect::invalid_input, {"empty"}},
      {"huge_count_header.off", Expect::parse_error, {"353535235358", "truncated"}},
      {"truncated.off", Expect::parse_error, {"face", "line ends after 2 of 3 vertex indices"}},
      {"nonmanifold_edge.off", Expect::invalid_input, {"edge (0, 1) is shared by 3 faces", "non-manifold"}},
      {"nonmanifold_vertex.off", Expect::invalid_input, {"vertex 0 is non-manifold", "2 separate fans"}},
      {"non_manif_hole.ply",
       Expect::invalid_input,
       {"vertex 167 is non-manifold", "non-manifold vertices: 167, 214, 230, 246, 247"}},
      {"moebius.off", Expect::invalid_input, {"not orientable"}},
      {"inconsistent_orientation.off",
       Expect::invalid_input,
       {"same direction", "inconsistent orientation", "flipping"}},
      {"degenerate_faces.off", Expect::invalid_input, {"face 5 (8, 1, 2) is degenerate (zero area)", "5, 8"}},
      {"degtri_sliding.off", Expect::invalid_input, {"degenerate (zero area)"}},
      {"duplicated_vertices_soup.off", Expect::valid, {"18 vertices share their position"}},
      {"duplicated_vertex_crack.off", Expect::valid, {"vertices 0 and 4"}},
      {"isolated_vertices.off", Expect::valid, {"dropped 3 unreferenced vertices (4, 5, 6)"}},
      {"nan_coordinates.off",
       Expect::invalid_input,
       {"vertex 2 has a non-finite coordinate (y = nan)", "2, 4"}},
      {"bad_indices.off", Expect::parse_error, {"negative vertex index -1"}},
  };
  return list;
}

TEST(Corpus, BadMeshesFailClearly) {
  const auto folder = kMeshes / "bad";
  if (!std::filesystem::exists(folder)) GTEST_SKIP() << "no corpus at " << folder;
  for (const BadMesh& bad : bad_meshes()) {
    const auto path = folder / bad.file;
    if (!std::filesystem::exists(path)) continue;
    SCOPED_TRACE(bad.file);
    std::string message;
    Expect got = Expect::valid;
    try {
      TriangleMesh mesh = read_mesh(path);
      try {
        const ValidationReport report = validate_mesh(mesh, bad.file);
        for (const auto& w : report.warnings) message += w + "\n";
      } catch (const InvalidInput& e) {
        got = Expect::invalid_input;
        message = e.what();
      }
    } catch (const ParseError& e) {
      got = Expect::parse_error;
      message = e.what();
    }
    EXPECT_EQ(got, bad.expect) << message;
    EXPECT_NE(message.find(bad.file), std::string::npos) << message;  // the file is named
    for (const auto& f : bad.fragments)
      EXPECT_NE(message.find(f), std::string::npos) << message << "\nmissing: " << f;
  }
}

TEST(Corpus, EveryBadFileIsCovered) {
  const auto folder = kMeshes / "bad";
  if (!std::filesystem::exists(folder)) GTEST_SKIP();
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    bool listed = false;
    for (const BadMesh& bad : bad_meshes()) listed = listed || name == bad.file;
    EXPECT_TRUE(listed) << name << " has no expectation in corpus_test.cpp";
  }
}

TEST(Corpus, IsolatedVerticesAreAnErrorWhenNotDropped) {
  const auto path = kMeshes / "bad" / "isolated_vertices.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP();
  TriangleMesh mesh = read_mesh(path);
  try {
    validate_mesh(mesh, "isolated_vertices.off", {.drop_unreferenced_vertices = false});
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("3 vertices are not used by any face: 4, 5, 6"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace isoremesh
