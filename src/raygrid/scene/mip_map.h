// A mip map of a texture: the image and its box-filtered halvings down to 1x1, looked up
// trilinearly for a footprint in texture coordinates (the renderer sizes it from the pixel's).
#pragma once

#include <vector>

#include "raygrid/scene/image.h"

namespace raygrid {

class MipMap {
 public:
  MipMap() = default;
  // Level 0 is base; each next level averages 2x2 texels of the one before (wrapping, as
  // lookups do), halving each side rounded up, down to 1x1.
  explicit MipMap(const Image& base);

  int levelCount() const { return int(m_levels.size()); }
  const Image& level(int i) const { return m_levels[std::size_t(i)]; }

  // The texture at (s, t) averaged over a footprint `width` wide in texture coordinates (1: the
  // whole texture): bilinear lookups in the two levels whose texels bracket that width, blended
  // by the level's fraction. A width below one texel of level 0 is level 0's bilinear lookup.
  Color trilinear(double s, double t, double width) const;

 private:
  std::vector<Image> m_levels;
};

}  // namespace raygrid
