// The real viewer window under Xvfb, driven by --script: a move replaces the picture at once,
// the new view's frames hold nothing of the old one, a resize changes the film, quitting is
// clean; and without a display the command fails fast in one line.
#include <algorithm>

#include <gtest/gtest.h>

#include "raygrid/io/camera_path.h"
#include "viewer_test_support.h"

namespace raygrid::viewertest {
namespace {

#ifdef RAYGRID_HAVE_VIEWER

struct ScriptRun {
  int status = -1;
  std::string out, err;
  std::vector<FrameRecord> frames;
};

ScriptRun runScript(const TempDir& dir, const std::string& script, const std::string& extraArgs = "") {
  writeFile(dir.path / "flip.ray", kFlipScene);
  writeFile(dir.path / "input.txt", script);
  const std::string cmd = "cd '" + dir.path.string() +
                          "' && '" RAYGRID_BINARY
                          "' view flip.ray --res 32x32 --scale 2 --spp 4 --script input.txt --dump-frames frames " +
                          extraArgs + " > out.txt 2> err.txt\n";
  writeFile(dir.path / "run.sh", cmd);
  ScriptRun r;
  r.status = runUnderXvfb(dir.path / "run.sh");
  r.out = readFile(dir.path / "out.txt");
  r.err = readFile(dir.path / "err.txt");
  r.frames = readIndex(dir.path / "frames");
  return r;
}

Image frameImage(const TempDir& dir, const FrameRecord& f) {
  return loadImage((dir.path / "frames" / f.file).string());
}

TEST(ViewerScript, MoveFlushesTheOldViewAndResizeChangesTheFilm) {
  if (!haveTool("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir dir("viewer_script");
  const int dragMs = 500;
  const ScriptRun r = runScript(dir, "300 key c\n" + std::to_string(dragMs) +
                                         " drag left 0 10 64 10   # the whole width: half a turn\n"
                                         "800 key c\n"
                                         "900 resize 80 48\n"
                                         "1300 quit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_FALSE(r.frames.empty()) << r.err;

  // Before the drag: the first view, complete and red.
  const FrameRecord* lastOld = nullptr;
  for (const auto& f : r.frames)
    if (f.view == 1) lastOld = &f;
  ASSERT_NE(lastOld, nullptr);
  EXPECT_TRUE(lastOld->finished);
  EXPECT_EQ(countColours(frameImage(dir, *lastOld)).red, 32 * 32);

  // After it: every frame of view 2 is free of red, the first comes within one refresh and the
  // picture ends up entirely green.
  std::vector<const FrameRecord*> moved;
  for (const auto& f : r.frames)
    if (f.view == 2) moved.push_back(&f);
  ASSERT_FALSE(moved.empty());
  // Within one refresh (100 ms) of the last frame of the old view, with as much again as slack
  // for a machine busy with parallel tests.
  EXPECT_LE(moved.front()->timeMs - lastOld->timeMs, 100 + 100) << "first frame of the new view came late";
  EXPECT_GE(moved.front()->timeMs, dragMs);
  for (const FrameRecord* f : moved) {
    const ColourCount c = countColours(frameImage(dir, *f));
    EXPECT_EQ(c.red, 0) << f->file << " shows the old view";
    EXPECT_EQ(c.other, 0) << f->file;
  }
  EXPECT_EQ(countColours(frameImage(dir, *moved.back())).green, 32 * 32);

  // The resize restarts at window size / scale, still without any red.
  const FrameRecord& last = r.frames.back();
  EXPECT_GT(last.view, 2);
  EXPECT_EQ(last.width, 40);
  EXPECT_EQ(last.height, 24);
  const ColourCount c = countColours(frameImage(dir, last));
  EXPECT_EQ(c.red, 0);
  if (last.finished) {
    EXPECT_EQ(c.green, 40 * 24);
  }

  // C printed the camera in the file's (JHU: full angle) convention, before and after.
  EXPECT_NE(r.out.find("#camera 0 0 5  0 0 -1  0 1 0  0.6\n"), std::string::npos) << r.out;
  const auto second = r.out.find("#camera", r.out.find("#camera") + 1);
  ASSERT_NE(second, std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" 0 -5  ", second), std::string::npos) << r.out.substr(second, 80);
  EXPECT_NE(r.out.find("status t_ms="), std::string::npos);
  EXPECT_NE(r.out.find("summary refreshes="), std::string::npos);
}

TEST(ViewerScript, RunTimeControlsRebuildTheGridAndChangeSettings) {
  if (!haveTool("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir dir("viewer_controls");
  const ScriptRun r = runScript(dir,
                                "200 key g\n400 key shift+g\n500 key ]\n600 key l\n650 key o\n700 key p\n800 key p\n"
                                "850 key shift+s\n900 key h\n1000 key escape\n",
                                "--grid 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("grid 3x3x3 = 27 cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("grid 2x2x2 = 8 cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("spp=8"), std::string::npos);
  EXPECT_NE(r.out.find("saved flip-view-001.png"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir.path / "flip-view-001.png"));
  EXPECT_NE(r.out.find("raygrid view keys:"), std::string::npos);
  // Whatever the controls did, the picture stays the red view: no restart showed anything else.
  for (const auto& f : r.frames) EXPECT_EQ(countColours(frameImage(dir, f)).green, 0) << f.file;
}

TEST(ViewerScript, BadScriptIsRefusedWithItsLine) {
  if (!haveTool("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir dir("viewer_badscript");
  const ScriptRun r = runScript(dir, "100 key w\n200 key nosuchkey\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("input.txt:2: unknown key 'nosuchkey'"), std::string::npos) << r.err;
}

TEST(ViewerScript, RecordWritesACameraPathThatPlayShowsInTurn) {
  if (!haveTool("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir dir("viewer_record");
  const ScriptRun recorded =
      runScript(dir, "300 key c\n500 drag left 0 10 64 10\n800 key c\n1000 quit\n", "--record path.txt");
  ASSERT_EQ(recorded.status, 0) << recorded.err;
  const std::vector<CameraDesc> path = readCameraPath((dir.path / "path.txt").string(), Dialect::Jhu);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_EQ(path[0].eye, Vec3(0, 0, 5));
  EXPECT_LT(path[1].eye.z, -4.9);  // half a turn round the scene

  // Played back: the red side complete first, then the green side, without a key pressed.
  TempDir play("viewer_play");
  fs::copy_file(dir.path / "path.txt", play.path / "path.txt");
  const ScriptRun r = runScript(play, "3000 quit\n", "--play path.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_FALSE(r.frames.empty());
  bool redComplete = false;
  for (const auto& f : r.frames)
    if (f.view == 1 && f.finished) redComplete = countColours(frameImage(play, f)).red == 32 * 32;
  EXPECT_TRUE(redComplete);
  const FrameRecord& last = r.frames.back();
  EXPECT_EQ(last.view, 2);
  EXPECT_TRUE(last.finished);
  EXPECT_EQ(countColours(frameImage(play, last)).green, 32 * 32);
}

#endif  // RAYGRID_HAVE_VIEWER

TEST(ViewerScript, WithoutADisplayItSaysSoInOneLineAndFails) {
  TempDir dir("viewer_nodisplay");
  writeFile(dir.path / "flip.ray", kFlipScene);
  const std::string cmd = "cd '" + dir.path.string() +
                          "' && env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER timeout 20 '" RAYGRID_BINARY
                          "' view flip.ray > out.txt 2> err.txt";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(WEXITSTATUS(status), 124) << "timed out";
  const std::string err = readFile(dir.path / "err.txt");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
#ifdef RAYGRID_HAVE_VIEWER
  EXPECT_NE(err.find("no display"), std::string::npos) << err;
#else
  EXPECT_NE(err.find("no viewer"), std::string::npos) << err;
#endif
}

}  // namespace
}  // namespace raygrid::viewertest
