// The command line as a newcomer meets it: --version, a mistyped subcommand or option named
// with the nearest right one, and one definition of every shading option for render and view.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "cli_test_support.h"

namespace raygrid::clitest {
namespace {

TEST(CommandLine, VersionPrintsTheProjectVersion) {
  Scratch dir("version");
  const RunResult r = runRaygrid(dir, "--version");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("^raygrid [0-9]+\\.[0-9]+"))) << r.out;
}

TEST(CommandLine, UnknownSubcommandIsNamedWithTheList) {
  Scratch dir("subcommand");
  RunResult r = runRaygrid(dir, "foo");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("unknown subcommand 'foo'"), std::string::npos) << r.err;
  for (const char* sub : {"render", "view", "info", "bench"}) EXPECT_NE(r.err.find(sub), std::string::npos) << r.err;
  r = runRaygrid(dir, "rendr scene.ray");
  EXPECT_NE(r.err.find("did you mean render?"), std::string::npos) << r.err;
}

TEST(CommandLine, MistypedOptionGetsTheNearestOne) {
  Scratch dir("option");
  RunResult r = runRaygrid(dir, "render '" + kDefaultScene + "' --sp 4 -o out.png");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("unknown option --sp; did you mean --spp?"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.png"));
  r = runRaygrid(dir, "view '" + kDefaultScene + "' --max-dept=3");
  EXPECT_NE(r.err.find("unknown option --max-dept; did you mean --max-depth?"), std::string::npos) << r.err;
  // Nothing near: no guess.
  r = runRaygrid(dir, "info '" + kDefaultScene + "' --frobnicate");
  EXPECT_NE(r.err.find("unknown option --frobnicate"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
}

// The help line of an option: its name, type, limits and default as CLI11 prints them.
std::string helpLine(const std::string& help, const std::string& option) {
  std::istringstream in(help);
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, std::regex("^\\s+" + option + "([\\s{=]|$)"))) return line;
  return "";
}

TEST(CommandLine, RenderAndViewShareEveryShadingOption) {
  Scratch dir("shading");
  const std::string render = runRaygrid(dir, "render --help").out;
  const std::string view = runRaygrid(dir, "view --help").out;
  for (const char* option : {"--spp",
                             "--seed",
                             "--threads",
                             "--max-depth",
                             "--light-radius",
                             "--gloss",
                             "--shadow-rays",
                             "--glossy-rays",
                             "--dialect",
                             "--lenient",
                             "--nff-cones",
                             "--grid",
                             "--grid-lambda",
                             "--grid-nested",
                             "--grid-memory",
                             "--no-default-light",
                             "--texture-filter",
                             "--look-from",
                             "--look-at",
                             "--up",
                             "--fov",
                             "--aperture",
                             "--focus-distance",
                             "--exposure",
                             "--tonemap",
                             "--light-sampling"}) {
    const std::string line = helpLine(render, option);
    EXPECT_FALSE(line.empty()) << "render lacks " << option;
    EXPECT_EQ(line, helpLine(view, option)) << option;
  }
  // The default and the limits are the ones shown.
  EXPECT_NE(helpLine(render, "--spp").find("=16"), std::string::npos) << helpLine(render, "--spp");
  EXPECT_NE(helpLine(render, "--max-depth").find("[0 - 255]"), std::string::npos) << helpLine(render, "--max-depth");
  // view --help names every format it reads.
  EXPECT_NE(view.find(".nff.xz"), std::string::npos) << view;
  EXPECT_NE(view.find(".gltf"), std::string::npos) << view;
}

TEST(CommandLine, RenderAndViewRefuseTheSameOutOfRangeValues) {
  Scratch dir("limits");
  for (const char* bad : {"--spp 0", "--spp 1048577", "--max-depth 256", "--shadow-rays 0", "--glossy-rays 1025",
                          "--threads -1", "--gloss -1", "--light-radius -0.5"}) {
    for (const char* sub : {"render", "view"}) {
      const bool render = std::string(sub) == "render";
      const RunResult r =
          runRaygrid(dir, std::string(sub) + " '" + kDefaultScene + "' " + bad + (render ? " -o x.png" : ""),
                     "env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER");
      EXPECT_NE(r.status, 0) << sub << " " << bad;
      const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
      EXPECT_NE(r.err.find(option), std::string::npos) << sub << " " << bad << ": " << r.err;
    }
  }
  // And accept the same values at the edges (render renders; view then finds no display, or
  // says that the build has no viewer).
  for (const char* sub : {"render", "view"}) {
    const RunResult r = runRaygrid(dir,
                                   std::string(sub) + " '" + kDefaultScene +
                                       "' --res 4 --spp 1 --max-depth 0 --shadow-rays 1 --glossy-rays 1" +
                                       (std::string(sub) == "render" ? " -q -o edge.png" : ""),
                                   "env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER");
    if (std::string(sub) == "render")
      EXPECT_EQ(r.status, 0) << r.err;
    else
#ifdef RAYGRID_HAVE_VIEWER
      EXPECT_NE(r.err.find("no display"), std::string::npos) << r.err;
#else
      EXPECT_NE(r.err.find("this build has no viewer"), std::string::npos) << r.err;
#endif
  }
}

}  // namespace
}  // namespace raygrid::clitest
