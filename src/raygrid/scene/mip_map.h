// A mip map of a texture: the image and its box-filtered halvings down to 1x1, looked up
// trilinearly for a footprint in texture coordinates (the renderer sizes it from the pixel's).
#pragma once

#include <vector>

#include "raygrid/scene/texture_image.h"

namespace raygrid {

class MipMap {
 public:
  MipMap() = default;
  // Level 0 is base; each next level averages 2x2 texels of the one before (wrapping, as
  // lookups do), halving each side rounded up, down to 1x1.
  explicit MipMap(const TextureImage& base);

  int levelCount() const { return int(m_levels.size()); }
  const TextureImage& level(int i) const { return m_levels[std::size_t(i)]; }

  // The texture at (s, t) averaged over a footprint `width` wide in texture coordinates (1: the
  // whole texture): bilinear lookups in the two levels whose texels bracket that width, blended
  // by the level's fraction. A width below one texel of level 0 is level 0's bilinear lookup.
  Color trilinear(double s, double t, double width) const;

 private:
  std::vector<TextureImage> m_levels;  // level 0 as read; the halvings in float
};

}  // namespace raygrid
