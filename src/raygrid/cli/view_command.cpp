// PLACEHOLDER: the 'view' subcommand.
#include <CLI/CLI.hpp>

#include "raygrid/cli/commands.h"

namespace raygrid {

void registerViewCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("view", "not implemented yet");
  cmd->callback([&exitCode] { exitCode = 2; });
}

}  // namespace raygrid
