#include "raygrid/distributed/work_plan.h"

#include <algorithm>

#include "raygrid/render/film.h"
#include "raygrid/render/renderer.h"

namespace raygrid {

WorkPlan::WorkPlan(const RenderSettings& settings)
    : m_width(settings.width),
      m_height(settings.height),
      m_tilesX((settings.width + Film::kTileSize - 1) / Film::kTileSize),
      m_tiles(m_tilesX * ((settings.height + Film::kTileSize - 1) / Film::kTileSize)),
      m_bounds(Renderer::passBoundaries(Renderer::samplesPerPixel(settings))) {}

WorkUnit WorkPlan::unit(int index) const {
  const int pass = index / m_tiles;
  return {pass, index % m_tiles, m_bounds[std::size_t(pass)], m_bounds[std::size_t(pass) + 1]};
}

int WorkPlan::tilePixels(int tile) const {
  const int x0 = (tile % m_tilesX) * Film::kTileSize, y0 = (tile / m_tilesX) * Film::kTileSize;
  return std::min(Film::kTileSize, m_width - x0) * std::min(Film::kTileSize, m_height - y0);
}

}  // namespace raygrid
