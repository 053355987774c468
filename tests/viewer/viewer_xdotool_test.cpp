// The real viewer window under Xvfb driven by X events from xdotool, as a user would: a drag
// turns the view half way round, the new view's frames hold nothing of the old one, Esc quits
// with status 0.
#include <gtest/gtest.h>

#include "viewer_test_support.h"

namespace raygrid::viewertest {
namespace {

TEST(ViewerXdotool, DragTurnsTheViewAndEscQuitsCleanly) {
#ifndef RAYGRID_HAVE_VIEWER
  GTEST_SKIP() << "this build has no viewer";
#else
  if (!haveTool("xvfb-run") || !haveTool("xdotool")) GTEST_SKIP() << "xvfb-run or xdotool is not installed";
  TempDir dir("viewer_xdotool");
  writeFile(dir.path / "flip.ray", kFlipScene);
  // The drag is made of several motion events, as a hand makes it; they add up to the whole
  // window width (64 pixels), which is half a turn round the pivot.
  const std::string script =
      "cd '" + dir.path.string() +
      "' || exit 99\n'" RAYGRID_BINARY
      "' view flip.ray --res 32x32 --scale 2 --spp 4 --dump-frames frames > out.txt 2> err.txt &\n"
      "pid=$!\n"
      "wid=$(timeout 15 xdotool search --sync --onlyvisible --name 'raygrid view' | head -1)\n"
      "[ -n \"$wid\" ] || { kill $pid; exit 98; }\n"
      "sleep 0.6\n"
      "xdotool mousemove --window $wid 0 10\n"
      "sleep 0.1\n"
      "xdotool mousedown 1\n"
      "for x in 16 32 48 64; do xdotool mousemove --window $wid $x 10; sleep 0.05; done\n"
      "xdotool mouseup 1\n"
      "sleep 0.6\n"
      "xdotool key --window $wid c\n"
      "sleep 0.2\n"
      "xdotool key --window $wid Escape 2>/dev/null\n"
      "wait $pid\n";
  writeFile(dir.path / "run.sh", script);
  const int status = runUnderXvfb(dir.path / "run.sh");
  const std::string err = readFile(dir.path / "err.txt");
  ASSERT_EQ(status, 0) << err;

  const auto frames = readIndex(dir.path / "frames");
  ASSERT_FALSE(frames.empty());
  long lastView = 0;
  for (const auto& f : frames) lastView = std::max(lastView, f.view);
  ASSERT_GT(lastView, 1) << "the drag did not restart the render";

  const FrameRecord* lastOld = nullptr;
  for (const auto& f : frames)
    if (f.view == 1) lastOld = &f;
  ASSERT_NE(lastOld, nullptr);
  EXPECT_EQ(countColours(loadImage((dir.path / "frames" / lastOld->file).string())).red, 32 * 32);

  // The last view looks at the green sphere; the views in between see both spheres, so any red
  // left over from them would show.
  const FrameRecord* finalFrame = nullptr;
  for (const auto& f : frames) {
    if (f.view != lastView) continue;
    const ColourCount c = countColours(loadImage((dir.path / "frames" / f.file).string()));
    EXPECT_EQ(c.red, 0) << f.file;
    finalFrame = &f;
  }
  ASSERT_NE(finalFrame, nullptr);
  EXPECT_TRUE(finalFrame->finished);
  EXPECT_EQ(countColours(loadImage((dir.path / "frames" / finalFrame->file).string())).green, 32 * 32);
  EXPECT_NE(readFile(dir.path / "out.txt").find(" 0 -5  "), std::string::npos) << "C after the turn";
#endif
}

}  // namespace
}  // namespace raygrid::viewertest
