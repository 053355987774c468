// PLACEHOLDER: the 'bench' subcommand.
#include <CLI/CLI.hpp>

#include "raygrid/cli/commands.h"

namespace raygrid {

void registerBenchCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("bench", "not implemented yet");
  cmd->callback([&exitCode] { exitCode = 2; });
}

}  // namespace raygrid
