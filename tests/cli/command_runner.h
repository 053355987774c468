// What the tests that run the raygrid binary share: where it and the default scene are, a scratch
// folder per test process, a shell command's exit status and stderr, and a file's bytes.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace raygrid::command_test {

inline const std::string kBinary = RAYGRID_BINARY;
inline const std::string kDefaultScene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";

inline std::filesystem::path tempDir() {
  const auto d = std::filesystem::temp_directory_path() / ("raygrid_cli_" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d;
}

// Where run() leaves the stderr of the last command.
inline std::string stderrPath() { return "/tmp/raygrid_cli_stderr_" + std::to_string(getpid()); }

inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Runs a shell command, returns its exit status.
inline int run(const std::string& cmd) {
  const int status = std::system((cmd + " 2>" + stderrPath()).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string lastStderr() { return readBytes(stderrPath()); }

}  // namespace raygrid::command_test
