// The viewer renders with every shading option render takes: its finished frame, dumped with
// --dump-frames, is byte for byte render's PNG for the same non-default options. Runs in SDL's
// offscreen driver, named on purpose, so it needs no Xvfb.
#ifdef RAYGRID_HAVE_VIEWER
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "../cli/cli_test_support.h"

namespace raygrid::clitest {
namespace {

TEST(ViewerShadingOptions, FinishedFrameIsRendersImage) {
  Scratch dir("viewer_shading");
  writeText(dir / "quit.txt", "2500 quit\n");
  const std::string options =
      "--res 32x24 --spp 2 --seed 3 --max-depth 1 --shadow-rays 2 --glossy-rays 2 --light-radius 0.3 --gloss 0.2";
  const std::string scene = "'" + kDefaultScene + "' " + options;
  RunResult r = runRaygrid(dir, "view " + scene + " --scale 1 --script quit.txt --dump-frames frames",
                           "env -u DISPLAY -u WAYLAND_DISPLAY SDL_VIDEODRIVER=offscreen");
  ASSERT_EQ(r.status, 0) << r.err;
  r = runRaygrid(dir, "render " + scene + " -q -o render.png");
  ASSERT_EQ(r.status, 0) << r.err;
  r = runRaygrid(dir, "render '" + kDefaultScene + "' --res 32x24 --spp 2 --seed 3 -q -o defaults.png");
  ASSERT_EQ(r.status, 0) << r.err;

  // The last frame marked finished (column 8 of the index).
  std::istringstream index(readText(dir / "frames" / "index.tsv"));
  std::string line, finishedFile;
  std::getline(index, line);
  while (std::getline(index, line)) {
    std::istringstream fields(line);
    std::string frame, file, column;
    fields >> frame >> file;
    for (int i = 3; i <= 8; ++i) fields >> column;
    if (column == "1") finishedFile = file;
  }
  ASSERT_FALSE(finishedFile.empty()) << "no finished frame in 2.5 s";
  const std::string shown = readText(dir / "frames" / finishedFile);
  EXPECT_EQ(shown, readText(dir / "render.png"));
  EXPECT_NE(shown, readText(dir / "defaults.png")) << "the options change the picture";
}

}  // namespace
}  // namespace raygrid::clitest

#else
#include <gtest/gtest.h>
TEST(ViewerShadingOptions, Skipped) { GTEST_SKIP() << "this build has no viewer"; }
#endif  // RAYGRID_HAVE_VIEWER
