// The viewer's input-script format: each command expands to the primitive events it promises,
// in time order, and every malformed line is refused with its line number.
#ifdef RAYGRID_HAVE_VIEWER
#include "raygrid/viewer/input_script.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace raygrid {
namespace {

using T = ScriptEventType;

TEST(InputScript, KeyIsAPressAndARelease) {
  const auto ev = parseInputScript("120 key w\n");
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].type, T::KeyDown);
  EXPECT_EQ(ev[1].type, T::KeyUp);
  EXPECT_EQ(ev[0].timeMs, 120);
  EXPECT_EQ(ev[0].key, "w");
  EXPECT_FALSE(ev[0].shift);
  EXPECT_EQ(ev[0].line, 1);
}

TEST(InputScript, ModifiersAndAliasesAreNormalised) {
  const auto ev = parseInputScript(
      "0 key shift+g\n1 key G\n2 key esc\n3 key plus\n4 key ctrl+s\n5 key Left\n6 keydown "
      "minus\n7 keyup minus\n8 key ]\n");
  ASSERT_EQ(ev.size(), 16u);
  EXPECT_EQ(ev[0].key, "g");
  EXPECT_TRUE(ev[0].shift);
  EXPECT_EQ(ev[2].key, "g");
  EXPECT_TRUE(ev[2].shift);
  EXPECT_EQ(ev[4].key, "escape");
  EXPECT_EQ(ev[6].key, "+");
  EXPECT_EQ(ev[8].key, "s");
  EXPECT_TRUE(ev[8].ctrl);
  EXPECT_EQ(ev[10].key, "left");
  EXPECT_EQ(ev[12].type, T::KeyDown);
  EXPECT_EQ(ev[12].key, "-");
  EXPECT_EQ(ev[13].type, T::KeyUp);
  EXPECT_EQ(ev[14].key, "]");
}

TEST(InputScript, InstantDragIsDownOneMoveUp) {
  const auto ev = parseInputScript("300 drag left 10 10 60 20");
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(ev[0].type, T::MouseDown);
  EXPECT_EQ(ev[0].button, MouseButton::Left);
  EXPECT_EQ(ev[0].x, 10);
  EXPECT_EQ(ev[1].type, T::MouseMove);
  EXPECT_EQ(ev[1].x, 60);
  EXPECT_EQ(ev[1].y, 20);
  EXPECT_EQ(ev[1].button, MouseButton::Left);
  EXPECT_EQ(ev[2].type, T::MouseUp);
  for (const auto& e : ev) EXPECT_EQ(e.timeMs, 300);
}

TEST(InputScript, TimedDragSpreadsItsMovesEvenly) {
  const auto ev = parseInputScript("100 drag right 0 0 100 50 200\n");
  const int moves = 200 * kDragMovesPer100Ms / 100;
  ASSERT_EQ(int(ev.size()), moves + 2);
  EXPECT_EQ(ev.front().button, MouseButton::Right);
  EXPECT_EQ(ev[1].timeMs, 100 + 200 / moves);
  EXPECT_EQ(ev[ev.size() - 2].x, 100);
  EXPECT_EQ(ev[ev.size() - 2].y, 50);
  EXPECT_EQ(ev.back().timeMs, 300);
  for (std::size_t i = 1; i < ev.size(); ++i) EXPECT_LE(ev[i - 1].timeMs, ev[i].timeMs);
}

TEST(InputScript, MoveWheelResizeQuit) {
  const auto ev =
      parseInputScript("# a comment\n\n 10 move 3 4  # trailing\n20 wheel -2\n400 resize 256 128\n900 quit\n");
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(ev[0].type, T::MouseMove);
  EXPECT_EQ(ev[0].line, 3);
  EXPECT_EQ(ev[0].y, 4);
  EXPECT_EQ(ev[1].type, T::Wheel);
  EXPECT_EQ(ev[1].wheel, -2);
  EXPECT_EQ(ev[2].type, T::Resize);
  EXPECT_EQ(ev[2].x, 256);
  EXPECT_EQ(ev[2].y, 128);
  EXPECT_EQ(ev[3].type, T::Quit);
  EXPECT_EQ(ev[3].timeMs, 900);
}

void expectError(const char* text, const char* fragment) {
  try {
    parseInputScript(text, "s.txt");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(InputScript, MalformedLinesAreRefusedWithTheirLine) {
  expectError("10 key w\nxx key w\n", "s.txt:2:");
  expectError("10 jump\n", "unknown command 'jump'");
  expectError("10 key\n", "usage: TIME key NAME");
  expectError("10 drag up 1 2 3 4\n", "unknown mouse button");
  expectError("10 drag left 1 2 3\n", "usage: TIME drag");
  expectError("10 resize 0 10\n", "at least 1");
  expectError("10 move 1 two\n", "expected an integer y");
  expectError("50 quit\n10 quit\n", "before the previous");
  expectError("-5 quit\n", "negative");
  expectError("10\n", "TIME COMMAND");
  expectError("10 quit now\n", "usage: TIME quit");
}

TEST(InputScript, PlayerReleasesEachEventOnceWhenDue) {
  ScriptPlayer p(parseInputScript("0 key a\n100 wheel 1\n250 quit\n"));
  EXPECT_EQ(p.nextTimeMs(), 0);
  EXPECT_EQ(p.due(0).size(), 2u);
  EXPECT_TRUE(p.due(50).empty());
  EXPECT_EQ(p.nextTimeMs(), 100);
  EXPECT_EQ(p.due(260).size(), 2u);
  EXPECT_TRUE(p.finished());
  EXPECT_EQ(p.nextTimeMs(), -1);
}

TEST(InputScript, MissingFileIsAClearError) {
  EXPECT_THROW(loadInputScript("/nonexistent/script.txt"), std::runtime_error);
}

}  // namespace
}  // namespace raygrid

#else
#include <gtest/gtest.h>
TEST(InputScript, Skipped) { GTEST_SKIP() << "this build has no viewer"; }
#endif  // RAYGRID_HAVE_VIEWER
