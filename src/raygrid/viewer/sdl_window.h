// The viewer's SDL2 window: shows a linear film image scaled up by an integer factor with
// nearest-neighbour pixels, clamped to 8 bits the way PNG output is.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raygrid/scene/image.h"

struct SDL_Window;

namespace raygrid {

// Linear value to an 8-bit display value: clamp to [0, 1], NaN to 0, round to nearest
// (the same rule as the PNG writer, so a saved frame and the window agree byte for byte).
std::uint8_t toDisplayByte(double v);

// Text drawn over the picture in the window only (never in saved or dumped frames).
struct WindowOverlay {
  std::vector<std::string> status;  // fields of the bottom bar, wrapped to the window's width
  std::vector<std::string> help;    // lines of a box in the top-left corner; empty: no box
};

// Owns one resizable window drawn through its software surface: no GPU, so it behaves the same
// under Xvfb as on a desktop, and nearest-neighbour scaling is exact.
class SdlWindow {
 public:
  // SDL video must be initialised. Throws std::runtime_error with SDL's reason on failure.
  SdlWindow(const std::string& title, int width, int height);
  ~SdlWindow();
  SdlWindow(const SdlWindow&) = delete;
  SdlWindow& operator=(const SdlWindow&) = delete;

  // Draws image with each film pixel as a scale×scale block from the top-left corner; the rest
  // of the window is dark grey. Returns false if the window surface could not be had.
  bool present(const Image& image, int scale, const WindowOverlay& overlay = {});
  void setTitle(const std::string& title);
  void setSize(int width, int height);
  // Size of the drawable area in window pixels, as the window system reports it now.
  void size(int& width, int& height) const;
  std::uint32_t id() const;
  SDL_Window* handle() const { return m_window; }

 private:
  SDL_Window* m_window = nullptr;
  std::string m_title;
};

}  // namespace raygrid
