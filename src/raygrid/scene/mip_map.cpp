#include "raygrid/scene/mip_map.h"

#include <algorithm>
#include <cmath>

namespace raygrid {

namespace {

Image halve(const Image& src) {
  Image dst(std::max(1, (src.width + 1) / 2), std::max(1, (src.height + 1) / 2));
  for (int y = 0; y < dst.height; ++y)
    for (int x = 0; x < dst.width; ++x) {
      const int x0 = (2 * x) % src.width, x1 = (2 * x + 1) % src.width;
      const int y0 = (2 * y) % src.height, y1 = (2 * y + 1) % src.height;
      dst.at(x, y) = (src.at(x0, y0) + src.at(x1, y0) + src.at(x0, y1) + src.at(x1, y1)) * 0.25;
    }
  return dst;
}

}  // namespace

MipMap::MipMap(const Image& base) {
  if (base.empty()) return;
  m_levels.push_back(base);
  while (m_levels.back().width > 1 || m_levels.back().height > 1) m_levels.push_back(halve(m_levels.back()));
}

Color MipMap::trilinear(double s, double t, double width) const {
  if (m_levels.empty()) return Color(1.0);
  const Image& base = m_levels.front();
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
