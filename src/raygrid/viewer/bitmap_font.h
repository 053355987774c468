// A 5×7 pixel font drawn by hand for the viewer's status bar and help overlay, so the window
// can show text without a font library. ASCII only; lower case is drawn as upper case.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace raygrid {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;  // one blank column between characters
inline constexpr int kTextLineHeight = 9;

// Rows top to bottom; bit 4 is the leftmost column. Unknown characters give '?', space is blank.
const std::array<std::uint8_t, kGlyphHeight>& glyphRows(char c);

// Width in pixels of text drawn at scale pixels per font pixel (no trailing blank column).
inline int textWidth(std::string_view text, int scale) {
  return text.empty() ? 0 : (int(text.size()) * kGlyphAdvance - 1) * scale;
}

// Calls plot(px, py) for every lit pixel of text with its top-left corner at (x, y).
template <class Plot>
void rasterizeText(std::string_view text, int x, int y, int scale, Plot&& plot) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto& rows = glyphRows(text[i]);
    const int gx = x + int(i) * kGlyphAdvance * scale;
    for (int row = 0; row < kGlyphHeight; ++row)
      for (int col = 0; col < kGlyphWidth; ++col)
        if (rows[row] & (0x10 >> col))
          for (int sy = 0; sy < scale; ++sy)
            for (int sx = 0; sx < scale; ++sx) plot(gx + col * scale + sx, y + row * scale + sy);
  }
}

}  // namespace raygrid
