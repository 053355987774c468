// Shared by the command-line tests: a scratch folder per test and running the raygrid
// binary with its exit status, stdout and stderr captured.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../io/ray_test_support.h"

namespace raygrid::clitest {

namespace fs = std::filesystem;

inline const std::string kBinary = RAYGRID_BINARY;
inline const std::string kDefaultScene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";
inline fs::path publicScenes() { return fs::path(RAYGRID_SHARED_SCENES) / "public"; }

inline std::string readText(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline void writeText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A fresh folder, removed afterwards (the .ray tests' scratch folder); the name is only a label.
class Scratch : public raygrid::testing::ScratchDir {
 public:
  explicit Scratch(const std::string& /*label*/) {}
  fs::path operator/(const std::string& name) const { return path() / name; }
};

struct RunResult {
  int status = -1;  // exit status, -1 if killed by a signal
  std::string out, err;
};

// Runs `raygrid ARGS` through the shell (ARGS may hold redirections or env settings before
// the binary via `prefix`), in folder dir.
inline RunResult runRaygrid(const Scratch& dir, const std::string& args, const std::string& prefix = "") {
  const fs::path out = dir / ".stdout", err = dir / ".stderr";
  const std::string cmd = "cd '" + dir.path().string() + "' && " + prefix + " '" + kBinary + "' " + args + " >'" +
                          out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readText(out);
  r.err = readText(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

}  // namespace raygrid::clitest
