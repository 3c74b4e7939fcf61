// write_mesh() and read_mesh() as a whole: format by extension, atomic writes (nothing is left
// behind and the target is untouched when a write fails: missing folder, invalid mesh, the file
// size limit hit mid-write, a rename onto a folder), and file-level read errors.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <string>

#include "io/io_test_support.h"
#include "isoremesh/errors.h"
#include "isoremesh/io.h"

namespace isoremesh {
namespace {

using test::TempDir;

TEST(Format, FromExtensionCaseInsensitive) {
  EXPECT_EQ(format_from_path("a/b/horse.OBJ"), MeshFormat::obj);
  EXPECT_EQ(format_from_path("x.off"), MeshFormat::off);
  EXPECT_EQ(format_from_path("x.tar.Ply"), MeshFormat::ply);
  EXPECT_EQ(format_from_path("/tmp/x.stL"), MeshFormat::stl);
  EXPECT_THROW(format_from_path("x.gltf"), InvalidOptions);
  EXPECT_THROW(format_from_path("noextension"), InvalidOptions);
  EXPECT_THROW(format_from_path("obj"), InvalidOptions);
}

TEST(Write, EveryFormatRoundTripsThroughDisk) {
  TempDir dir;
  const TriangleMesh original = test::octahedron();
  for (const char* name : {"m.obj", "m.off", "m.ply", "m.stl", "m.PLY"}) {
    SCOPED_TRACE(name);
    write_mesh(dir / name, original);
    const TriangleMesh back = read_mesh(dir / name);
    ASSERT_EQ(back.num_vertices(), original.num_vertices());
    ASSERT_EQ(back.num_faces(), original.num_faces());
    if (format_from_path(name) != MeshFormat::stl) {
      EXPECT_EQ(back.positions, original.positions);
      EXPECT_EQ(back.faces, original.faces);
      continue;
    }
    // STL welding numbers vertices by first use; the corners must still be the same points
    // (small integers: exact in floats).
    for (std::size_t f = 0; f < back.num_faces(); ++f) {
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(back.positions[back.faces[f][k]], original.positions[original.faces[f][k]]);
    }
  }
  for (const std::string& entry : dir.entries()) EXPECT_EQ(entry.find(".tmp"), std::string::npos) << entry;
}

TEST(Write, OverwritesAnExistingFile) {
  TempDir dir;
  test::write_bytes(dir / "m.off", "old content");
  write_mesh(dir / "m.off", test::cube());
  EXPECT_EQ(read_mesh(dir / "m.off").num_faces(), 12U);
  EXPECT_EQ(dir.entries().size(), 1U);
}

TEST(Write, IntoAMissingFolderThrowsIOErrorAndCreatesNothing) {
  TempDir dir;
  const auto target = dir.path() / "missing" / "m.ply";
  try {
    write_mesh(target, test::cube());
    FAIL() << "no error";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find("m.ply"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "missing"));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Write, InvalidMeshLeavesTheTargetUntouched) {
  TempDir dir;
  test::write_bytes(dir / "m.obj", "precious");
  TriangleMesh bad = test::cube();
  bad.faces[3][1] = 8;  // out of range
  for (const char* name : {"m.obj", "m.stl"}) {
    try {
      write_mesh(dir / name, bad);
      ADD_FAILURE() << "no error";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("face 3 has a vertex index 8 out of range"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(test::read_bytes(dir / "m.obj"), "precious");
  EXPECT_EQ(dir.entries().size(), 1U);
}

TEST(Write, SinglePrecisionRefusesCoordinatesBeyondTheFloatRange) {
  TempDir dir;
  TriangleMesh m = test::octahedron();
  m.positions[4].z = 1e39;
  EXPECT_THROW(write_mesh(dir / "m.ply", m, {.single_precision = true}), InvalidInput);
  EXPECT_THROW(write_mesh(dir / "m.stl", m), InvalidInput);  // binary STL is always float
  EXPECT_TRUE(dir.entries().empty());
  write_mesh(dir / "m.ply", m);  // doubles are fine
  EXPECT_EQ(read_mesh(dir / "m.ply").positions[4].z, 1e39);
}

TEST(Write, FailureInTheMiddleRemovesTheTemporaryFile) {
  TempDir dir;
  test::write_bytes(dir / "big.ply", "precious");
  const TriangleMesh big = test::awkward_grid(200, 5);  // about 2 MB: more than one buffer
  // Make the kernel refuse to grow any file past 64 KiB (EFBIG instead of SIGXFSZ).
  rlimit old_limit{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit limit = old_limit;
  limit.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  bool threw = false;
  std::string message;
  try {
    write_mesh(dir / "big.ply", big);
  } catch (const IOError& e) {
    threw = true;
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw);
  EXPECT_NE(message.find("big.ply"), std::string::npos) << message;
  EXPECT_EQ(test::read_bytes(dir / "big.ply"), "precious");
  EXPECT_EQ(dir.entries().size(), 1U);
}

TEST(Write, RenameFailureRemovesTheTemporaryFile) {
  TempDir dir;
  std::filesystem::create_directories(dir / "m.off" / "inside");  // the target is a non-empty folder
  EXPECT_THROW(write_mesh(dir / "m.off", test::cube()), IOError);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.off"});
  EXPECT_TRUE(std::filesystem::is_directory(dir / "m.off" / "inside"));
}

TEST(Read, FileLevelErrors) {
  TempDir dir;
  try {
    read_mesh(dir / "absent.off");
    ADD_FAILURE() << "no error";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.off"), std::string::npos) << e.what();
  }
  std::filesystem::create_directories(dir / "folder.ply");
  EXPECT_THROW(read_mesh(dir / "folder.ply"), IOError);
  test::write_bytes(dir / "empty.obj", "");
  try {
    read_mesh(dir / "empty.obj");
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_mesh(dir / "mesh.3ds"), InvalidOptions);
}

}  // namespace
}  // namespace isoremesh
