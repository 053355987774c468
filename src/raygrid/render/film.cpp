#include "raygrid/render/film.h"

#include <algorithm>

namespace raygrid {

Film::Film(int width, int height)
    : m_width(width),
      m_height(height),
      m_colour(std::size_t(width) * height),
      m_weight(std::size_t(width) * height),
      m_tileLocks(std::size_t(tilesX()) * tilesY()),
      m_version(m_tileLocks.size(), 0),
      m_dirty(m_tileLocks.size(), 0),
      m_stale(m_tileLocks.size(), 0),
      m_hasPreview(m_tileLocks.size(), 0),
      m_resolvedVersion(m_tileLocks.size(), ~std::uint64_t(0)) {}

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
  const auto k = std::size_t(tileIndex);
  const TileRect r = tileRect(tileIndex);
  std::lock_guard lock(m_tileLocks[k]);
  for (int y = 0; y < r.h; ++y) {
    Color* colour = &m_colour[std::size_t(r.y0 + y) * m_width + r.x0];
    double* weight = &m_weight[std::size_t(r.y0 + y) * m_width + r.x0];
    const Color* cs = colourSums + y * r.w;
    const double* ws = weightSums + y * r.w;
    // Onto a stale tile as onto a zeroed one: 0 + s, not s, so that a -0 sum gives the same +0.
    if (m_stale[k])
      for (int x = 0; x < r.w; ++x) {
        colour[x] = Color{} + cs[x];
        weight[x] = 0.0 + ws[x];
      }
    else
      for (int x = 0; x < r.w; ++x) {
        colour[x] += cs[x];
        weight[x] += ws[x];
      }
  }
  m_stale[k] = 0;
  ++m_version[k];
  m_dirty[k] = 1;
}

void Film::enablePreviews() {
  if (m_preview.empty()) m_preview.resize(m_colour.size());
}

void Film::commitPreview(int tileIndex, const Color* colours) {
  const auto k = std::size_t(tileIndex);
  forTilePixels(tileIndex, [&](std::size_t i, int local) { m_preview[i] = colours[local]; });
  std::lock_guard lock(m_tileLocks[k]);
  m_hasPreview[k] = 1;
  ++m_version[k];
  m_dirty[k] = 1;
}

void Film::clear() {
  for (int t = 0; t < tileCount(); ++t) {
    const auto k = std::size_t(t);
    std::lock_guard lock(m_tileLocks[k]);
    if (!m_dirty[k]) continue;
    m_stale[k] = 1;
    ++m_version[k];
    m_dirty[k] = 0;
    m_hasPreview[k] = 0;
  }
}

Image Film::resolve() const {
  Image img(m_width, m_height);
  for (int t = 0; t < tileCount(); ++t)
    forTilePixels(t, [&](std::size_t i, int) { img.pixels[i] = pixelValue(i, std::size_t(t)); });
  return img;
}

void Film::resolveChanged(Image& out) const {
  std::lock_guard resolving(m_resolveMutex);
  if (out.width != m_width || out.height != m_height) {
    out = Image(m_width, m_height);
    std::fill(m_resolvedVersion.begin(), m_resolvedVersion.end(), ~std::uint64_t(0));
  }
  for (int t = 0; t < tileCount(); ++t) {
    const auto k = std::size_t(t);
    const TileRect r = tileRect(t);
    std::lock_guard lock(m_tileLocks[k]);
    if (m_resolvedVersion[k] == m_version[k]) continue;
    m_resolvedVersion[k] = m_version[k];
    for (int y = 0; y < r.h; ++y)
      for (int x = 0; x < r.w; ++x) {
        const std::size_t i = std::size_t(r.y0 + y) * m_width + (r.x0 + x);
        out.pixels[i] = pixelValue(i, k);
      }
  }
}

Image Film::weights() const {
  Image img(m_width, m_height);
  for (int t = 0; t < tileCount(); ++t)
    forTilePixels(t, [&](std::size_t i, int) { img.pixels[i] = Color(m_stale[std::size_t(t)] ? 0.0 : m_weight[i]); });
  return img;
}

}  // namespace raygrid
