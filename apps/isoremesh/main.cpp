// isoremesh: the command-line tool, a thin layer over the library.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <vector>

#include "commands.h"
#include "huge_pages.h"
#include "isoremesh/errors.h"

int main(int argc, char** argv) {
  using namespace isoremesh;
  cli::use_huge_pages(argv);
  cli::tune_allocator();
  CLI::App app{"isoremesh: isotropic surface remeshing by direct resampling (Fuhrmann et al. 2010)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "isoremesh 0.1.0");
  std::vector<cli::Command> commands{cli::add_remesh_command(app), cli::add_stats_command(app),
                                     cli::add_generate_command(app), cli::add_density_command(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? cli::kExitOk : cli::kExitBadInput;
  }
  try {
    for (const auto& command : commands)
      if (command.app->parsed()) return command.run();
  } catch (const ParseError& e) {
    fmt::print(stderr, "isoremesh: error: {}\n", e.what());
    return cli::kExitBadInput;
  } catch (const InvalidInput& e) {
    fmt::print(stderr, "isoremesh: error: {}\n", e.what());
    return cli::kExitBadInput;
  } catch (const InvalidOptions& e) {
    fmt::print(stderr, "isoremesh: error: {}\n", e.what());
    return cli::kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "isoremesh: error: {}\n", e.what());
    return cli::kExitFailure;
  }
  return cli::kExitFailure;
}
