#include "raygrid/scene/texture_image.h"

#include <cmath>
#include <utility>

namespace raygrid {

namespace {
int wrap(int i, int n) {
  // Without a division where it can: inside the image, or a power-of-two size (two's complement
  // keeps the low bits of a negative i as the remainder's wrap would).
  if (unsigned(i) < unsigned(n)) return i;
  if ((n & (n - 1)) == 0) return i & (n - 1);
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

namespace {

// Texel i (the index of its first sample) of each stored format, as at() and bilinear() read it.
struct ScaledTexels {
  template <class Sample>
  Color operator()(const Sample* samples, std::size_t i) const {
    return Color(samples[i], samples[i + 1], samples[i + 2]) * scale;
  }
  double scale;
};
struct FloatTexels {
  Color operator()(const float* samples, std::size_t i) const {
    return Color(double(samples[i]), double(samples[i + 1]), double(samples[i + 2]));
  }
};

}  // namespace

template <class Visit>
auto TextureImage::withTexels(Visit&& visit) const {
  switch (m_format) {
    case Format::U8:
      return visit(m_u8.data(), ScaledTexels{m_scale});
    case Format::U16:
      return visit(m_u16.data(), ScaledTexels{m_scale});
    case Format::F32:
      break;
  }
  return visit(m_f32.data(), FloatTexels{});
}

Color TextureImage::at(int x, int y) const {
  const std::size_t i = 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
  return withTexels([i](const auto* samples, auto texel) { return texel(samples, i); });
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
  // x0 and y0 already lie in [0, n): the next texel wraps only at the last, with no division.
  const int x1 = x0 + 1 == width ? 0 : x0 + 1, y1 = y0 + 1 == height ? 0 : y0 + 1;
  // The format looked at once for the four texels, not once each.
  const auto w = std::size_t(width);
  const std::size_t i00 = 3 * (std::size_t(y0) * w + std::size_t(x0)),
                    i10 = 3 * (std::size_t(y0) * w + std::size_t(x1));
  const std::size_t i01 = 3 * (std::size_t(y1) * w + std::size_t(x0)),
                    i11 = 3 * (std::size_t(y1) * w + std::size_t(x1));
  return withTexels([&](const auto* samples, auto texel) {
    return texel(samples, i00) * ((1 - ax) * (1 - ay)) + texel(samples, i10) * (ax * (1 - ay)) +
           texel(samples, i01) * ((1 - ax) * ay) + texel(samples, i11) * (ax * ay);
  });
}

}  // namespace raygrid
