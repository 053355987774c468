#include "raygrid/cli/commands.h"

#include <algorithm>
#include <exception>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "raygrid/io/nearest_word.h"

namespace raygrid {

namespace {

std::vector<std::string> subcommandNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

// Every spelling of every option of cmd, with its dashes.
std::vector<std::string> optionNames(const CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* o : cmd.get_options()) {
    for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
    for (const std::string& n : o->get_snames()) names.push_back("-" + n);
  }
  return names;
}

// CLI11's failure message, with the nearest option named for each unknown one.
std::string failureMessage(const CLI::App* app, const CLI::Error& e) {
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    const CLI::App* cmd = app;
    for (const CLI::App* sub : app->get_subcommands()) cmd = sub;  // the subcommand that ran, if any
    std::string out;
    const std::vector<std::string> known = optionNames(*cmd);
    for (const std::string& arg : app->remaining(true)) {
      if (arg.size() < 2 || arg[0] != '-') continue;
      const std::string name = arg.substr(0, arg.find('='));
      const std::string nearest = nearestWord(name, known);
      out += fmt::format("raygrid {}: unknown option {}{}\n", cmd->get_name(), name,
                         nearest.empty() ? "" : fmt::format("; did you mean {}?", nearest));
    }
    if (!out.empty()) return out + fmt::format("Run 'raygrid {} --help' for the options.\n", cmd->get_name());
  }
  return CLI::FailureMessage::simple(app, e);
}

}  // namespace

int runCli(int argc, char** argv) {
  CLI::App app{"raygrid: a uniform-grid ray tracer (render, view, info, bench)", "raygrid"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("raygrid ") + RAYGRID_VERSION);
  app.failure_message(failureMessage);
  int exitCode = 0;
  registerRenderCommand(app, exitCode);
  registerInfoCommand(app, exitCode);
  registerViewCommand(app, exitCode);
  registerBenchCommand(app, exitCode);
  // CLI11 would call a stray word merely "not expected".
  if (const auto names = subcommandNames(app);
      argc > 1 && argv[1][0] != '-' && std::find(names.begin(), names.end(), argv[1]) == names.end()) {
    const std::string nearest = nearestWord(argv[1], names);
    fmt::print(stderr, "raygrid: unknown subcommand '{}'{}; the subcommands are {} (raygrid --help)\n", argv[1],
               nearest.empty() ? "" : fmt::format(" (did you mean {}?)", nearest), fmt::join(names, ", "));
    return 1;
  }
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
