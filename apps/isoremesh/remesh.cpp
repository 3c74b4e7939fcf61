// `isoremesh remesh`: placeholder until the pipeline lands.
#include "commands.h"

namespace isoremesh::cli {

Command add_remesh_command(CLI::App& parent) {
  Command command;
  command.app = parent.add_subcommand("remesh", "Remesh INPUT to exactly N vertices (being written)");
  command.run = [] { return kExitFailure; };
  return command;
}

}  // namespace isoremesh::cli
