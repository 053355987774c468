// Entry point of the raygrid command line; each subcommand lives in its own file and registers
// itself on the CLI11 app. Callbacks store the process exit status; nothing here throws out.
#pragma once

namespace CLI {
class App;
}

namespace raygrid {

int runCli(int argc, char** argv);

// The summaries --help lists, shared with the lean raygrid, which registers view and bench by
// name only (delegated_commands.cpp).
inline constexpr const char* kViewSummary = "open an interactive window whose picture refines progressively";
inline constexpr const char* kBenchSummary = "time raygrid against Embree on primary, shadow and secondary rays";

// Each adds one subcommand whose callback writes the exit status into exitCode.
void registerRenderCommand(CLI::App& app, int& exitCode);
void registerInfoCommand(CLI::App& app, int& exitCode);
void registerViewCommand(CLI::App& app, int& exitCode);
void registerBenchCommand(CLI::App& app, int& exitCode);

}  // namespace raygrid
