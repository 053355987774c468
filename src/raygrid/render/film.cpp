#include "raygrid/render/film.h"

#include <algorithm>

namespace raygrid {

Film::Film(int width, int height)
    : m_width(width),
      m_height(height),
      m_colour(std::size_t(width) * height),
      m_weight(std::size_t(width) * height),
      m_tileLocks(std::size_t(tilesX()) * tilesY()) {}

Film::TileRect Film::tileRect(int tileIndex) const {
  const int x0 = (tileIndex % tilesX()) * kTileSize, y0 = (tileIndex / tilesX()) * kTileSize;
  return {x0, y0, std::min(kTileSize, m_width - x0), std::min(kTileSize, m_height - y0)};
}

template <class F>
void Film::forTilePixels(int tileIndex, F&& f) const {
  const TileRect r = tileRect(tileIndex);
  std::lock_guard lock(m_tileLocks[std::size_t(tileIndex)]);
  for (int y = 0; y < r.h; ++y)
    for (int x = 0; x < r.w; ++x) f(std::size_t(r.y0 + y) * m_width + (r.x0 + x), y * r.w + x);
}

void Film::commitTile(int tileIndex, const Color* colourSums, const double* weightSums) {
  forTilePixels(tileIndex, [&](std::size_t i, int local) {
    m_colour[i] += colourSums[local];
    m_weight[i] += weightSums[local];
  });
}

void Film::clear() {
  for (int t = 0; t < tileCount(); ++t)
    forTilePixels(t, [&](std::size_t i, int) {
      m_colour[i] = {};
      m_weight[i] = 0;
    });
}

Image Film::resolve() const {
  Image img(m_width, m_height);
  for (int t = 0; t < tileCount(); ++t)
    forTilePixels(t,
                  [&](std::size_t i, int) { img.pixels[i] = m_weight[i] > 0 ? m_colour[i] / m_weight[i] : Color{}; });
  return img;
}

Image Film::weights() const {
  Image img(m_width, m_height);
  for (int t = 0; t < tileCount(); ++t)
    forTilePixels(t, [&](std::size_t i, int) { img.pixels[i] = Color(m_weight[i]); });
  return img;
}

}  // namespace raygrid
