#include "raygrid/cli/full_program.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include "raygrid/distributed/launch_environment.h"

namespace raygrid {

bool needsFullProgram(int argc, char** argv) {
  if (launchedRankCount() > 1) return true;
  // The top level has no option that takes a value, so the first word is the subcommand.
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.empty() || arg[0] == '-') continue;
    return arg == "view" || arg == "bench";
  }
  return false;
}

int execFullProgram(char** argv) {
  // /proc/self/exe rather than argv[0]: the program may have been found through PATH or a link.
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    fmt::print(stderr, "raygrid: cannot find this executable's folder (/proc/self/exe: {})\n", ec.message());
    return 1;
  }
  const std::filesystem::path full = self.parent_path() / RAYGRID_FULL_PROGRAM;
  execv(full.c_str(), argv);
  fmt::print(stderr,
             "raygrid: cannot run {}: {} ('raygrid view', 'raygrid bench' and launches of several ranks run there)\n",
             full.string(), std::strerror(errno));
  return 1;
}

}  // namespace raygrid
