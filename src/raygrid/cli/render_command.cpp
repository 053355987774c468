// PLACEHOLDER: the 'render' subcommand.
#include <CLI/CLI.hpp>

#include "raygrid/cli/commands.h"

namespace raygrid {

void registerRenderCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("render", "not implemented yet");
  cmd->callback([&exitCode] { exitCode = 2; });
}

}  // namespace raygrid
