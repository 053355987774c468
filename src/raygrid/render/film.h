// Film: per-pixel weighted colour sums and weight sums, readable at any moment.
// A pixel's value is Σ w·c / Σ w over its finished samples: Gaussian weights normalized per pixel.
#pragma once

#include <cstdint>
#include <mutex>
#include <vector>

#include "raygrid/scene/bulk_allocator.h"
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
  // Makes room for previews; only while nothing else uses the film.
  void enablePreviews();
  // A tile's preview (after enablePreviews): colours shown where the tile has no sample yet (a coarse pass's blocks,
  // already enlarged to the tile's pixels, tile-locally indexed like commitTile's).
  void commitPreview(int tileIndex, const Color* colours);
  // Empties the tiles committed since the last clear (a new film is already empty), previews too:
  // they read as zero until their next commit, which stores its sums instead of adding them.
  void clear();

  // Σ w·c / Σ w; where Σ w == 0 the tile's preview, black without one.
  Image resolve() const;
  // The same into `out`, dividing again only the tiles changed since the last call (all of them
  // when out's size is not the film's). For one reader that keeps its image (the viewer).
  void resolveChanged(Image& out) const;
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
  // Huge pages: faulting a 1024² film in 4 KiB pages took a tenth of a depth render's process.
  SceneVector<Color> m_colour;
  SceneVector<double> m_weight;
  mutable std::vector<std::mutex> m_tileLocks;
  // Per tile, under its lock: bumped by every commit and clear; dirty since the last clear.
  std::vector<std::uint64_t> m_version;
  std::vector<std::uint8_t> m_dirty;
  // Per tile, under its lock: its sums are what was there before the last clear and read as zero.
  // A clear then writes no pixel, and the next commit writes each pixel without reading it.
  std::vector<std::uint8_t> m_stale;
  std::vector<std::uint8_t> m_hasPreview;  // per tile, under its lock
  SceneVector<Color> m_preview;            // sized by enablePreviews
  Color pixelValue(std::size_t pixel, std::size_t tile) const {
    if (!m_stale[tile] && m_weight[pixel] > 0) return m_colour[pixel] / m_weight[pixel];
    return m_hasPreview[tile] ? m_preview[pixel] : Color{};
  }
  // The tile versions resolveChanged last wrote, under m_resolveMutex.
  mutable std::mutex m_resolveMutex;
  mutable std::vector<std::uint64_t> m_resolvedVersion;
};

}  // namespace raygrid
