#include "raygrid/scene/mip_map.h"

#include <algorithm>
#include <cmath>

namespace raygrid {

namespace {

TextureImage halve(const TextureImage& src) {
  const int w = std::max(1, (src.width + 1) / 2), h = std::max(1, (src.height + 1) / 2);
  std::vector<float> rgb(std::size_t(w) * std::size_t(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int x0 = (2 * x) % src.width, x1 = (2 * x + 1) % src.width;
      const int y0 = (2 * y) % src.height, y1 = (2 * y + 1) % src.height;
      const Color c = (src.at(x0, y0) + src.at(x1, y0) + src.at(x0, y1) + src.at(x1, y1)) * 0.25;
      float* out = &rgb[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3];
      out[0] = float(c.x);
      out[1] = float(c.y);
      out[2] = float(c.z);
    }
  return TextureImage::fromFloats(w, h, std::move(rgb));
}

}  // namespace

MipMap::MipMap(const TextureImage& base) {
  if (base.empty()) return;
  m_levels.push_back(base);
  while (m_levels.back().width > 1 || m_levels.back().height > 1) m_levels.push_back(halve(m_levels.back()));
}

Color MipMap::trilinear(double s, double t, double width) const {
  if (m_levels.empty()) return Color(1.0);
  const TextureImage& base = m_levels.front();
  const double texels = width * std::max(base.width, base.height);
  const double lod = texels > 1 ? std::log2(texels) : 0.0;
  const int last = levelCount() - 1;
  if (!(lod < last)) return m_levels.back().bilinear(s, t);  // also a NaN width
  const int i = int(lod);
  const double f = lod - i;
  const Color a = m_levels[std::size_t(i)].bilinear(s, t);
  return f == 0 ? a : a * (1 - f) + m_levels[std::size_t(i) + 1].bilinear(s, t) * f;
}

}  // namespace raygrid
