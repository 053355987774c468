// What the window draws besides the navigation: the 8-bit conversion agrees with the PNG writer
// byte for byte, and the overlay font covers what the status bar and help print.
#ifdef RAYGRID_HAVE_VIEWER
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "raygrid/io/image_io.h"
#include "raygrid/viewer/bitmap_font.h"
#include "raygrid/viewer/sdl_window.h"
#include "raygrid/viewer/viewer.h"

namespace raygrid {
namespace {

TEST(DisplayByte, ClampsAndRoundsLikeThePngWriter) {
  EXPECT_EQ(toDisplayByte(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_EQ(toDisplayByte(-3), 0);
  EXPECT_EQ(toDisplayByte(7), 255);
  EXPECT_EQ(toDisplayByte(1), 255);
  EXPECT_EQ(toDisplayByte(0.5 / 255), 1);  // halves round up

  // A ramp through every byte boundary, written as PNG and read back.
  Image ramp(256 * 4, 1);
  for (int i = 0; i < ramp.width; ++i) {
    const double v = (i / 4 + 0.25 * (i % 4)) / 255.0 - 0.01;
    ramp.at(i, 0) = Color{v, std::min(v * 1.5, 2.0), -v};
  }
  const auto path = std::filesystem::temp_directory_path() / ("raygrid_display_" + std::to_string(::getpid()) + ".png");
  saveImage(ramp, path.string());
  const Image back = loadImage(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(back.width, ramp.width);
  for (int i = 0; i < ramp.width; ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(int(std::lround(back.at(i, 0)[c] * 255)), toDisplayByte(ramp.at(i, 0)[c]))
          << "pixel " << i << " channel " << c;
}

TEST(BitmapFont, LowerCaseIsUpperCaseAndUnknownIsAQuestionMark) {
  EXPECT_EQ(glyphRows('a'), glyphRows('A'));
  EXPECT_EQ(glyphRows('~'), glyphRows('?'));
  EXPECT_EQ(glyphRows('\x01'), glyphRows('?'));
  for (auto row : glyphRows(' ')) EXPECT_EQ(row, 0);
  EXPECT_NE(glyphRows('O'), glyphRows('0'));
  for (auto row : glyphRows('W')) EXPECT_LT(row, 0x20) << "five columns only";
}

TEST(BitmapFont, EveryCharacterOfTheHelpHasItsOwnGlyph) {
  for (const char* p = viewerHelpText(); *p; ++p) {
    if (*p == '\n' || *p == ' ' || *p == '?') continue;
    EXPECT_NE(glyphRows(*p), glyphRows('?')) << "no glyph for '" << *p << "'";
  }
}

TEST(BitmapFont, RasterizeScalesAndAdvances) {
  EXPECT_EQ(textWidth("", 1), 0);
  EXPECT_EQ(textWidth("AB", 1), 11);
  EXPECT_EQ(textWidth("AB", 2), 22);
  int lit = 0, maxX = 0, maxY = 0;
  rasterizeText("I", 10, 20, 2, [&](int x, int y) {
    ++lit;
    maxX = std::max(maxX, x);
    maxY = std::max(maxY, y);
  });
  int bits = 0;
  for (auto row : glyphRows('I')) bits += __builtin_popcount(row);
  EXPECT_EQ(lit, bits * 4);
  EXPECT_LT(maxX, 10 + kGlyphWidth * 2);
  EXPECT_EQ(maxY, 20 + kGlyphHeight * 2 - 1);
}

}  // namespace
}  // namespace raygrid

#else
#include <gtest/gtest.h>
TEST(DisplayByte, Skipped) { GTEST_SKIP() << "this build has no viewer"; }
#endif  // RAYGRID_HAVE_VIEWER
