#include "raygrid/viewer/sdl_window.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <SDL.h>

namespace raygrid {

std::uint8_t toDisplayByte(double v) {
  if (!(v > 0)) return 0;  // also NaN
  return static_cast<std::uint8_t>(std::lround(std::min(v, 1.0) * 255.0));
}

SdlWindow::SdlWindow(const std::string& title, int width, int height) : m_title(title) {
  m_window = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED,
                              std::max(width, 1), std::max(height, 1), SDL_WINDOW_RESIZABLE | SDL_WINDOW_SHOWN);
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

bool SdlWindow::present(const Image& image, int scale) {
  // The surface is re-fetched every time: SDL replaces it when the window is resized.
  SDL_Surface* surface = SDL_GetWindowSurface(m_window);
  if (!surface) return false;
  const Uint32 background = SDL_MapRGB(surface->format, 32, 32, 32);
  SDL_FillRect(surface, nullptr, background);
  scale = std::max(scale, 1);
  const int shownW = std::min(image.width, surface->w / scale);
  const int shownH = std::min(image.height, surface->h / scale);
  if (shownW > 0 && shownH > 0) {
    if (SDL_MUSTLOCK(surface)) SDL_LockSurface(surface);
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
    if (SDL_MUSTLOCK(surface)) SDL_UnlockSurface(surface);
  }
  return SDL_UpdateWindowSurface(m_window) == 0;
}

}  // namespace raygrid
