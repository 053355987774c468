// The lean raygrid's view and bench: only their names and summaries, for --help and the list
// of subcommands; main() hands every command line naming them to raygrid-full before parsing.
#include <CLI/CLI.hpp>

#include "raygrid/cli/commands.h"

namespace raygrid {

void registerViewCommand(CLI::App& app, int& /*exitCode*/) { app.add_subcommand("view", kViewSummary); }

void registerBenchCommand(CLI::App& app, int& /*exitCode*/) { app.add_subcommand("bench", kBenchSummary); }

}  // namespace raygrid
