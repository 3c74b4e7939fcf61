// The CLI's subcommands. Each lives in its own file and registers itself on the parent app; the
// returned function runs it after parsing and returns the process exit status.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace isoremesh::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_remesh_command(CLI::App& parent);
Command add_stats_command(CLI::App& parent);
Command add_generate_command(CLI::App& parent);
Command add_density_command(CLI::App& parent);

//! Exit statuses shared by all subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   //!< I/O failure or a result that misses a guarantee
inline constexpr int kExitBadInput = 2;  //!< malformed or invalid input, bad options

}  // namespace isoremesh::cli
