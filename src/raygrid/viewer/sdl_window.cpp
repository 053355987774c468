#include "raygrid/viewer/sdl_window.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <SDL.h>

#include "raygrid/viewer/bitmap_font.h"

namespace raygrid {

namespace {

constexpr int kOverlayPad = 3;  // font pixels around overlay text

void putPixel(SDL_Surface* s, int x, int y, Uint32 p) {
  if (x < 0 || y < 0 || x >= s->w || y >= s->h) return;
  auto* dst =
      static_cast<Uint8*>(s->pixels) + std::ptrdiff_t(y) * s->pitch + std::ptrdiff_t(x) * s->format->BytesPerPixel;
  SDL_memcpy(dst, &p, s->format->BytesPerPixel);
}

// Darkens a rectangle to a third so that white text stays readable over any picture.
void shade(SDL_Surface* s, int x0, int y0, int x1, int y1) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, s->w), y1 = std::min(y1, s->h);
  const int bpp = s->format->BytesPerPixel;
  for (int y = y0; y < y1; ++y) {
    auto* row = static_cast<Uint8*>(s->pixels) + std::ptrdiff_t(y) * s->pitch;
    for (int x = x0; x < x1; ++x) {
      Uint32 p = 0;
      SDL_memcpy(&p, row + std::ptrdiff_t(x) * bpp, bpp);
      Uint8 r, g, b;
      SDL_GetRGB(p, s->format, &r, &g, &b);
      p = SDL_MapRGB(s->format, Uint8(r / 3), Uint8(g / 3), Uint8(b / 3));
      SDL_memcpy(row + std::ptrdiff_t(x) * bpp, &p, bpp);
    }
  }
}

// Greedy wrap of fields joined by two spaces into lines no wider than maxChars.
std::vector<std::string> wrapFields(const std::vector<std::string>& fields, std::size_t maxChars) {
  std::vector<std::string> lines;
  for (const std::string& f : fields) {
    if (!lines.empty() && lines.back().size() + 2 + f.size() <= maxChars)
      lines.back() += "  " + f;
    else
      lines.push_back(f);
  }
  return lines;
}

void drawOverlay(SDL_Surface* s, const WindowOverlay& o) {
  const int ts = s->w >= 1000 ? 2 : 1;  // text scale: readable without covering a small window
  const Uint32 white = SDL_MapRGB(s->format, 235, 235, 235);
  const int pad = kOverlayPad * ts, line = kTextLineHeight * ts;
  auto text = [&](const std::string& t, int x, int y) {
    rasterizeText(t, x, y, ts, [&](int px, int py) { putPixel(s, px, py, white); });
  };
  if (!o.status.empty()) {
    const auto maxChars = std::size_t(std::max(1, (s->w - 2 * pad) / (kGlyphAdvance * ts)));
    const auto lines = wrapFields(o.status, maxChars);
    const int top = s->h - int(lines.size()) * line - 2 * pad + 2 * ts;
    shade(s, 0, top, s->w, s->h);
    for (std::size_t i = 0; i < lines.size(); ++i) text(lines[i], pad, top + pad + int(i) * line);
  }
  if (!o.help.empty()) {
    int width = 0;
    for (const auto& l : o.help) width = std::max(width, textWidth(l, ts));
    shade(s, 0, 0, width + 2 * pad, int(o.help.size()) * line + 2 * pad);
    for (std::size_t i = 0; i < o.help.size(); ++i) text(o.help[i], pad, pad + int(i) * line);
  }
}
}  // namespace

std::uint8_t toDisplayByte(double v) {
  if (!(v > 0)) return 0;  // also NaN
  return static_cast<std::uint8_t>(std::lround(std::min(v, 1.0) * 255.0));
}

SdlWindow::SdlWindow(const std::string& title, int width, int height) : m_title(title) {
  m_window = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED, std::max(width, 1),
                              std::max(height, 1), SDL_WINDOW_RESIZABLE | SDL_WINDOW_SHOWN);
  if (!m_window) throw std::runtime_error(std::string("cannot open a window: ") + SDL_GetError());
}

SdlWindow::~SdlWindow() {
  if (m_window) SDL_DestroyWindow(m_window);
}

void SdlWindow::setTitle(const std::string& title) {
  if (title == m_title) return;  // X round trips are not free at 100 refreshes per second
  m_title = title;
  SDL_SetWindowTitle(m_window, title.c_str());
}

void SdlWindow::setSize(int width, int height) { SDL_SetWindowSize(m_window, width, height); }

void SdlWindow::size(int& width, int& height) const { SDL_GetWindowSize(m_window, &width, &height); }

std::uint32_t SdlWindow::id() const { return SDL_GetWindowID(m_window); }

bool SdlWindow::present(const Image& image, int scale, const WindowOverlay& overlay) {
  // The surface is re-fetched every time: SDL replaces it when the window is resized.
  SDL_Surface* surface = SDL_GetWindowSurface(m_window);
  if (!surface) return false;
  const Uint32 background = SDL_MapRGB(surface->format, 32, 32, 32);
  SDL_FillRect(surface, nullptr, background);
  scale = std::max(scale, 1);
  const int shownW = std::min(image.width, surface->w / scale);
  const int shownH = std::min(image.height, surface->h / scale);
  if (SDL_MUSTLOCK(surface)) SDL_LockSurface(surface);
  if (shownW > 0 && shownH > 0) {
    const int bpp = surface->format->BytesPerPixel;
    std::vector<Uint32> row(std::size_t(shownW) * scale);
    for (int y = 0; y < shownH; ++y) {
      // One scaled row is built once and copied to its scale lines.
      for (int x = 0; x < shownW; ++x) {
        const Color& c = image.at(x, y);
        const Uint32 p = SDL_MapRGB(surface->format, toDisplayByte(c.x), toDisplayByte(c.y), toDisplayByte(c.z));
        std::fill_n(row.begin() + std::ptrdiff_t(x) * scale, scale, p);
      }
      for (int k = 0; k < scale; ++k) {
        auto* dst = static_cast<Uint8*>(surface->pixels) + std::ptrdiff_t(y * scale + k) * surface->pitch;
        if (bpp == 4) {
          std::copy(row.begin(), row.end(), reinterpret_cast<Uint32*>(dst));
        } else {
          for (std::size_t i = 0; i < row.size(); ++i) SDL_memcpy(dst + i * bpp, &row[i], bpp);
        }
      }
    }
  }
  drawOverlay(surface, overlay);
  if (SDL_MUSTLOCK(surface)) SDL_UnlockSurface(surface);
  return SDL_UpdateWindowSurface(m_window) == 0;
}

}  // namespace raygrid
