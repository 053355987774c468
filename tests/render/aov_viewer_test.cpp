// The viewer's maps under Xvfb: M shows the cells visited through the same colour map as
// 'render --aov cells', and a grid rebuilt with G is shown in that map as soon as it is done.
#include <gtest/gtest.h>

#include <cmath>

#include "../viewer/viewer_test_support.h"
#include "raygrid/render/colour_map.h"

namespace raygrid::viewertest {
namespace {

#ifdef RAYGRID_HAVE_VIEWER

bool isByte(double channel, double expected) { return std::lround(channel * 255) == std::lround(expected * 255); }
bool is(const Color& p, const Color& expected) {
  return isByte(p.x, expected.x) && isByte(p.y, expected.y) && isByte(p.z, expected.z);
}

TEST(AovViewer, MShowsTheCellsMapAndKeepsItThroughAGridRebuild) {
  if (!haveTool("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir dir("aov_viewer");
  // The flip scene seen from further back: the rays round the spheres miss the grid's box.
  std::string scene = kFlipScene;
  scene.replace(scene.find("0 0 5 "), 6, "0 0 12 ");
  writeFile(dir.path / "flip.ray", scene);
  writeFile(dir.path / "input.txt", "300 key m\n1200 key g\n2400 key escape\n");
  writeFile(dir.path / "run.sh", "cd '" + dir.path.string() +
                                     "' && '" RAYGRID_BINARY
                                     "' view flip.ray --res 32x32 --scale 2 --spp 4 --grid 2 --script input.txt "
                                     "--dump-frames frames > out.txt 2> err.txt\n");
  ASSERT_EQ(runUnderXvfb(dir.path / "run.sh"), 0) << readFile(dir.path / "err.txt");
  const std::string out = readFile(dir.path / "out.txt");
  ASSERT_NE(out.find("grid 3x3x3 = 27 cells"), std::string::npos) << out;
  const auto frames = readIndex(dir.path / "frames");
  // The view before M is the shaded red sphere; the views after it (M's, then G's) are maps.
  long mapViews = 0;
  for (const auto& f : frames) {
    if (!f.finished || f.view < 2) continue;
    const Image img = loadImage((dir.path / "frames" / f.file).string());
    int bottom = 0, top = 0, red = 0;
    for (const Color& p : img.pixels) {
      bottom += is(p, viridis(0));  // rays that miss the grid's box visit no cell
      top += is(p, viridis(1));     // the most cells of the frame
      red += p.x > 0.5 && p.y < 0.1 && p.z < 0.1;
    }
    EXPECT_GT(bottom, 0) << f.file;
    EXPECT_GT(top, 0) << f.file;
    EXPECT_EQ(red, 0) << f.file;
    mapViews = std::max(mapViews, f.view);
  }
  EXPECT_GE(mapViews, 3) << "no finished frame after the rebuild";
}

#else
TEST(AovViewer, NeedsTheViewer) { GTEST_SKIP() << "built without the viewer"; }
#endif

}  // namespace
}  // namespace raygrid::viewertest
