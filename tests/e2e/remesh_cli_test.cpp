// Runs `isoremesh remesh` (when the CLI has been built): the allocator help of the program
// (apps/isoremesh/huge_pages.h: the restart with transparent huge pages, the heap faulted in on a
// background thread) changes timing only, so the output is the same byte for byte with both off.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const fs::path kBinary = fs::path(ISOREMESH_BINARY_DIR) / "isoremesh";

int run(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string contents(const fs::path& path) {
  std::error_code error;
  const auto size = fs::file_size(path, error);
  if (error) return {};
  std::string bytes(size, '\0');
  std::ifstream in(path, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  return in ? bytes : std::string();
}

TEST(RemeshCli, AllocatorHelpLeavesTheOutputUnchanged) {
  if (!fs::exists(kBinary)) GTEST_SKIP() << "isoremesh CLI not built at " << kBinary;
  const fs::path dir = fs::temp_directory_path() / ("isoremesh_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string binary = kBinary.string();
  const fs::path input = dir / "torus.ply";
  ASSERT_EQ(run(binary + " generate bumpy-torus " + input.string() + " --quiet"), 0);
  const std::string remesh = " remesh " + input.string() + " ";
  const std::string options = " -n 2000 --iterations 20 --quiet";
  ASSERT_EQ(run(binary + remesh + (dir / "with.ply").string() + options), 0);
  ASSERT_EQ(run("ISOREMESH_PREFAULT=0 ISOREMESH_HUGE_PAGES=0 " + binary + remesh +
                (dir / "without.ply").string() + options),
            0);
  const std::string with = contents(dir / "with.ply");
  EXPECT_FALSE(with.empty());
  EXPECT_EQ(with, contents(dir / "without.ply"));
  fs::remove_all(dir);
}

}  // namespace
