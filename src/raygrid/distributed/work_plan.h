// A frame cut into work units: one tile for one pass, numbered pass by pass, so that handing
// units out in order finishes each progressive pass before the next one starts.
#pragma once

#include <cstdint>
#include <vector>

#include "raygrid/render/render_settings.h"

namespace raygrid {

struct WorkUnit {
  int pass = 0, tile = 0;
  int firstSample = 0, endSample = 0;
};

class WorkPlan {
 public:
  explicit WorkPlan(const RenderSettings& settings);

  int width() const { return m_width; }
  int height() const { return m_height; }
  int unitCount() const { return passCount() * m_tiles; }
  int tileCount() const { return m_tiles; }
  int passCount() const { return int(m_bounds.size()) - 1; }
  WorkUnit unit(int index) const;
  // Eye samples in the whole frame: width · height · spp.
  std::uint64_t sampleCount() const { return std::uint64_t(m_width) * m_height * std::uint64_t(m_bounds.back()); }
  // Pixels of one tile (edge tiles are smaller).
  int tilePixels(int tile) const;

 private:
  int m_width, m_height, m_tilesX, m_tiles;
  std::vector<int> m_bounds;  // the renderer's pass boundaries
};

}  // namespace raygrid
