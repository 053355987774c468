#include "raygrid/scene/texture_image.h"

#include <cmath>
#include <utility>

namespace raygrid {

namespace {
int wrap(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}
}  // namespace

TextureImage TextureImage::fromBytes(int w, int h, std::vector<std::uint8_t> rgb, double scale) {
  TextureImage t;
  t.width = w, t.height = h, t.m_format = Format::U8, t.m_scale = scale, t.m_u8 = std::move(rgb);
  return t;
}

TextureImage TextureImage::fromShorts(int w, int h, std::vector<std::uint16_t> rgb, double scale) {
  TextureImage t;
  t.width = w, t.height = h, t.m_format = Format::U16, t.m_scale = scale, t.m_u16 = std::move(rgb);
  return t;
}

TextureImage TextureImage::fromFloats(int w, int h, std::vector<float> rgb) {
  TextureImage t;
  t.width = w, t.height = h, t.m_format = Format::F32, t.m_f32 = std::move(rgb);
  return t;
}

Color TextureImage::at(int x, int y) const {
  const std::size_t i = 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
  switch (m_format) {
    case Format::U8:
      return Color(m_u8[i], m_u8[i + 1], m_u8[i + 2]) * m_scale;
    case Format::U16:
      return Color(m_u16[i], m_u16[i + 1], m_u16[i + 2]) * m_scale;
    case Format::F32:
      break;
  }
  return Color(double(m_f32[i]), double(m_f32[i + 1]), double(m_f32[i + 2]));
}

Image TextureImage::toImage() const {
  Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image.at(x, y) = at(x, y);
  return image;
}

Color TextureImage::bilinear(double s, double t) const {
  if (empty()) return Color(1.0);
  // Image rows run top to bottom, texture t runs bottom to top.
  const double fx = s * width - 0.5;
  const double fy = (1.0 - t) * height - 0.5;
  const double x0f = std::floor(fx), y0f = std::floor(fy);
  const double ax = fx - x0f, ay = fy - y0f;
  const int x0 = wrap(int(x0f), width), y0 = wrap(int(y0f), height);
  const int x1 = wrap(x0 + 1, width), y1 = wrap(y0 + 1, height);
  return at(x0, y0) * ((1 - ax) * (1 - ay)) + at(x1, y0) * (ax * (1 - ay)) + at(x0, y1) * ((1 - ax) * ay) +
         at(x1, y1) * (ax * ay);
}

}  // namespace raygrid
