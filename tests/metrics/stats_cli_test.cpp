// Runs `isoremesh stats` (when the CLI has been built) on the shared corpus and checks its JSON
// against the corpus' MANIFEST.md: counts, topology, manifoldness and minimum angles.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kBinary = fs::path(ISOREMESH_BINARY_DIR) / "isoremesh";
const fs::path kMeshes = fs::path(ISOREMESH_SHARED_DIR) / "meshes";

struct CliRun {
  int status = -1;
  std::string out;
};

CliRun run_cli(const std::string& args) {
  CliRun r;
  const std::string command = kBinary.string() + " " + args + " 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class StatsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kBinary)) GTEST_SKIP() << "isoremesh CLI not built at " << kBinary;
    if (!fs::exists(kMeshes / "MANIFEST.md")) GTEST_SKIP() << "shared meshes not found";
  }
  static json stats(const std::string& file, const std::string& extra = "") {
    const CliRun r = run_cli("stats " + (kMeshes / file).string() + " --json " + extra);
    EXPECT_EQ(r.status, 0) << file;
    return json::parse(r.out, nullptr, false);
  }
};

struct ManifestRow {
  const char* file;
  std::size_t vertices, faces, components, boundary_loops;
  long genus;  // -1 = n/a
  bool edge_manifold;
  double min_angle_deg;  // from the "checks" lines, 3 significant digits
};

TEST_F(StatsCli, AgreesWithTheManifest) {
  const ManifestRow rows[] = {
      {"fandisk.obj", 6475, 12946, 1, 0, 0, true, 17.1},
      {"camelhead.off", 11381, 22704, 1, 1, 0, true, 0.553},
      {"cylinder_open.off", 400, 720, 1, 2, 0, true, 38.9},
      {"bones.off", 2154, 4204, 26, 0, 0, true, 2.69},
      {"fertility.off", 4494, 9000, 1, 0, 4, true, 5.43},
      {"couplingdown.off", 1841, 3714, 1, 0, 9, true, 3.12},
      {"openscad_logo.off", 4052, 8120, 1, 0, 5, true, 0.00243},
      {"bad/nonmanifold_edge.off", 5, 5, 1, 1, -1, false, 45.0},
      {"bad/nonmanifold_vertex.off", 7, 8, 1, 0, -1, true, 45.0},
      {"bad/moebius.off", 660, 1200, 1, 1, -1, true, 29.8},
      {"bad/degenerate_faces.off", 9, 9, 1, 1, -1, true, 0.0},
  };
  for (const ManifestRow& row : rows) {
    SCOPED_TRACE(row.file);
    if (!fs::exists(kMeshes / row.file)) continue;
    const json j = stats(row.file);
    ASSERT_TRUE(j.is_object());
    const json& m = j.at("mesh");
    EXPECT_EQ(m.at("vertices").get<std::size_t>(), row.vertices);
    EXPECT_EQ(m.at("faces").get<std::size_t>(), row.faces);
    EXPECT_EQ(m.at("components").get<std::size_t>(), row.components);
    EXPECT_EQ(m.at("boundary_loops").get<std::size_t>(), row.boundary_loops);
    if (row.genus >= 0)
      EXPECT_EQ(m.at("genus").get<long>(), row.genus);
    else
      EXPECT_TRUE(m.at("genus").is_null());
    EXPECT_EQ(m.at("edge_manifold").get<bool>(), row.edge_manifold);
    ASSERT_TRUE(m.at("min_angle_deg").is_number());
    EXPECT_NEAR(m.at("min_angle_deg").get<double>(), row.min_angle_deg, 0.005 * row.min_angle_deg + 1e-9);
  }
}

TEST_F(StatsCli, ReferenceGivesDistanceAndTopologyComparison) {
  const json self = stats("cylinder_open.off", "--ref " + (kMeshes / "cylinder_open.off").string());
  ASSERT_TRUE(self.is_object());
  EXPECT_TRUE(self.at("same_topology").get<bool>());
  EXPECT_LT(self.at("distance").at("hausdorff").get<double>(), 1e-9);
  EXPECT_TRUE(self.contains("reference"));

  const json other = stats("fertility.off", "--ref " + (kMeshes / "cylinder_open.off").string());
  ASSERT_TRUE(other.is_object());
  EXPECT_FALSE(other.at("same_topology").get<bool>());
  const json& d = other.at("distance");
  EXPECT_GT(d.at("hausdorff").get<double>(), 0.0);
  EXPECT_NEAR(d.at("relative_hausdorff").get<double>(),
              d.at("hausdorff").get<double>() / d.at("reference_diagonal").get<double>(), 1e-12);
  // Metro's box contains the reference's box and is enlarged: its ratio is the smaller one.
  EXPECT_LT(d.at("metro_relative_hausdorff").get<double>(), d.at("relative_hausdorff").get<double>());
}

TEST_F(StatsCli, HumanTableHasTheTableOneColumns) {
  const CliRun r = run_cli("stats " + (kMeshes / "fandisk.obj").string());
  EXPECT_EQ(r.status, 0);
  for (const char* label : {"vertices", "faces", "components", "boundary loops", "genus", "Min∠", "Avg∠",
                            "min angle < 30°", "valence 6"})
    EXPECT_NE(r.out.find(label), std::string::npos) << label;
}

}  // namespace
