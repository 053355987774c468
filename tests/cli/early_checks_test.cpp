// Errors that can be found without reading the scene are found before reading it: a bad option
// or an output that cannot be created is reported at once, and the probe leaves nothing behind.
#include <gtest/gtest.h>

#include <string>

#include "cli_test_support.h"

namespace raygrid::clitest {
namespace {

// A scene that fails to load: any error that is not about it was found first.
const char* kBrokenScene = "#shape_sphere -1 0 0 0 oops\n";

TEST(EarlyChecks, OutputThatCannotBeCreatedIsRefusedBeforeLoading) {
  Scratch dir("early_output");
  writeText(dir / "broken.ray", kBrokenScene);
  fs::create_directories(dir / "folder.png");
  struct Case {
    std::string output, expect;
  } cases[] = {
      {"/proc/out.png", "cannot create a file in '/proc'"},
      {"missing/out.png", "the folder 'missing' does not exist"},
      {"folder.png", "is a folder"},
      {"out.tiff", "unknown output extension"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.output);
    const RunResult r = runRaygrid(dir, "render broken.ray -o " + c.output);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("oops"), std::string::npos) << "the scene was read first: " << r.err;
  }
  // The folders probed hold nothing new.
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += e.path().filename() != ".stdout" ? 1 : 0;
  EXPECT_EQ(entries, 2u);  // broken.ray and folder.png
  EXPECT_TRUE(fs::is_empty(dir / "folder.png"));
}

TEST(EarlyChecks, ReadOnlyFolderIsRefusedBeforeLoading) {
  Scratch dir("early_read_only");
  writeText(dir / "broken.ray", kBrokenScene);
  fs::create_directories(dir / "ro");
  fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                  fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  // Root writes anywhere: the folder is read-only to the user nobody, as whom the command runs.
  std::string prefix;
  if (::geteuid() == 0) {
    if (std::system("command -v setpriv >/dev/null 2>&1") != 0) GTEST_SKIP() << "running as root without setpriv";
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups";
  }
  RunResult r = runRaygrid(dir, "render broken.ray -o ro/out.png", prefix);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot create a file in 'ro'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("oops"), std::string::npos) << "the scene was read first: " << r.err;
  // The viewer's frame folder, created with its parents, is checked the same way.
  r = runRaygrid(dir, "view broken.ray --dump-frames ro/frames/run1", prefix + " env -u DISPLAY");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--dump-frames ro/frames/run1: cannot create a file in"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir / "ro"));
}

TEST(EarlyChecks, BadOptionValuesAreRefusedBeforeLoading) {
  Scratch dir("early_options");
  writeText(dir / "broken.ray", kBrokenScene);
  for (const std::string& args :
       {std::string("--res 512x"), std::string("--grid 4x4"), std::string("--res 65536x65536")}) {
    SCOPED_TRACE(args);
    for (const char* sub : {"render", "view", "info", "bench"}) {
      const std::string subcommand = sub;
      if (subcommand == "info" && args.rfind("--res", 0) == 0) continue;  // info has no image
      const RunResult r =
          runRaygrid(dir, subcommand + " broken.ray " + args + (subcommand == "render" ? " -o o.png" : ""),
                     "env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER");
      EXPECT_NE(r.status, 0) << sub;
      EXPECT_EQ(r.err.find("oops"), std::string::npos) << sub << ": the scene was read first: " << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "o.png"));
}

TEST(EarlyChecks, BenchJsonInAFolderThatCannotHoldItIsRefusedBeforeLoading) {
  Scratch dir("early_json");
  writeText(dir / "broken.ray", kBrokenScene);
  const RunResult r = runRaygrid(dir, "bench broken.ray --peer none --json /proc/bench.json");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot create a file in '/proc'"), std::string::npos) << r.err;
}

TEST(EarlyChecks, ASuccessfulRenderLeavesOnlyItsImage) {
  Scratch dir("early_clean");
  const RunResult r = runRaygrid(dir, "render '" + kDefaultScene + "' --res 8 --spp 1 -q -o out.png");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"out.png"});
}

}  // namespace
}  // namespace raygrid::clitest
