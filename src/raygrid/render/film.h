// Film: per-pixel weighted colour sums and weight sums, readable at any moment.
// A pixel's value is Σ w·c / Σ w over its finished samples: Gaussian weights normalized per pixel.
#pragma once

#include <cstdint>
#include <mutex>
#include <vector>

#include "raygrid/scene/image.h"

namespace raygrid {

class Film {
 public:
  static constexpr int kTileSize = 16;

  Film(int width, int height);
  int width() const { return m_width; }
  int height() const { return m_height; }

  // Adds finished samples of a whole tile at once, under that tile's lock: a reader never sees
  // a pixel's colour without its weight. colour/weight are indexed tile-locally (x + y·tileW).
  void commitTile(int tileIndex, const Color* colourSums, const double* weightSums);
  void clear();

  Image resolve() const;  // Σ w·c / Σ w, black where Σ w == 0
  Image weights() const;  // Σ w in every channel (for tests)

  int tilesX() const { return (m_width + kTileSize - 1) / kTileSize; }
  int tilesY() const { return (m_height + kTileSize - 1) / kTileSize; }
  int tileCount() const { return tilesX() * tilesY(); }

 private:
  struct TileRect {
    int x0, y0, w, h;
  };
  TileRect tileRect(int tileIndex) const;
  // Calls f(pixelIndex, tileLocalIndex) for every pixel of a tile, under the tile's lock.
  template <class F>
  void forTilePixels(int tileIndex, F&& f) const;

  int m_width, m_height;
  std::vector<Color> m_colour;
  std::vector<double> m_weight;
  mutable std::vector<std::mutex> m_tileLocks;
};

}  // namespace raygrid
