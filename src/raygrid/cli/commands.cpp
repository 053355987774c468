#include "raygrid/cli/commands.h"

#include <exception>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

namespace raygrid {

int runCli(int argc, char** argv) {
  CLI::App app{"raygrid: a uniform-grid ray tracer (render, view, info, bench)"};
  app.require_subcommand(1);
  int exitCode = 0;
  registerRenderCommand(app, exitCode);
  registerInfoCommand(app, exitCode);
  registerViewCommand(app, exitCode);
  registerBenchCommand(app, exitCode);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    fmt::print(stderr, "raygrid: error: {}\n", e.what());
    return 1;
  }
  return exitCode;
}

}  // namespace raygrid
