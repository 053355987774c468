// The viewer without a display it can show a window on: an unreachable X display fails at once
// with the no-display message, and SDL's headless drivers run only when asked for by name and
// with a script to end the run. None of this needs Xvfb.
#ifdef RAYGRID_HAVE_VIEWER
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "../cli/cli_test_support.h"

namespace raygrid::clitest {
namespace {

// The environment of a machine with no window system but the one named in `env`.
const std::string kClean = "env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER";

struct Timed {
  RunResult result;
  double seconds = 0;
};

Timed timedView(const Scratch& dir, const std::string& env, const std::string& args) {
  const auto t0 = std::chrono::steady_clock::now();
  // The timeout only keeps a regression from hanging the suite; the limits are checked below.
  Timed t{runRaygrid(dir, "view '" + kDefaultScene + "' --res 16 " + args, "timeout 20 " + kClean + " " + env), 0};
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

TEST(ViewerDisplay, UnreachableDisplayFailsAtOnce) {
  Scratch dir("unreachable_display");
  writeText(dir / "quit.txt", "200 quit\n");
  for (const char* display : {"DISPLAY=:55", "DISPLAY=nosuchhost:0", "DISPLAY=:55 WAYLAND_DISPLAY=wayland-55"})
    for (const char* script : {"", "--script quit.txt"}) {
      SCOPED_TRACE(std::string(display) + " " + script);
      const Timed t = timedView(dir, display, script);
      EXPECT_EQ(t.result.status, 1) << t.result.err;
      EXPECT_NE(t.result.err.find("raygrid view: no display"), std::string::npos) << t.result.err;
      EXPECT_NE(t.result.err.find(std::string(display).substr(0, std::string(display).find(' '))), std::string::npos)
          << t.result.err;
      EXPECT_LT(t.seconds, 1.0);
      EXPECT_EQ(t.result.out, "");  // no window, so no status lines of a run
    }
}

TEST(ViewerDisplay, HeadlessDriversRunOnlyWhenNamedAndScripted) {
  Scratch dir("headless_driver");
  writeText(dir / "quit.txt", "200 quit\n");
  for (const char* driver : {"offscreen", "dummy"}) {
    SCOPED_TRACE(driver);
    const std::string env = std::string("SDL_VIDEODRIVER=") + driver;
    // Named, but nothing would end the run: refused, saying what would.
    Timed t = timedView(dir, env, "");
    EXPECT_EQ(t.result.status, 1) << t.result.err;
    EXPECT_NE(t.result.err.find("shows no window"), std::string::npos) << t.result.err;
    EXPECT_NE(t.result.err.find("--script"), std::string::npos) << t.result.err;
    EXPECT_LT(t.seconds, 1.0);
    // Named and scripted: the run the tests rely on, ending with the script.
    t = timedView(dir, env, "--script quit.txt");
    EXPECT_EQ(t.result.status, 0) << t.result.err;
    EXPECT_NE(t.result.out.find("summary refreshes="), std::string::npos) << t.result.out;
  }
}

}  // namespace
}  // namespace raygrid::clitest

#else
#include <gtest/gtest.h>
TEST(ViewerDisplay, Skipped) { GTEST_SKIP() << "this build has no viewer"; }
#endif  // RAYGRID_HAVE_VIEWER
