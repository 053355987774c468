// PLACEHOLDER: the 'info' subcommand.
#include <CLI/CLI.hpp>

#include "raygrid/cli/commands.h"

namespace raygrid {

void registerInfoCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("info", "not implemented yet");
  cmd->callback([&exitCode] { exitCode = 2; });
}

}  // namespace raygrid
