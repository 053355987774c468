// A texture's texels in the precision the file held them (8-bit, 16-bit or float), with the
// bilinear lookup shading uses: 3 bytes a texel for an 8-bit image, not the 24 of a Color.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "raygrid/math/vec3.h"
#include "raygrid/scene/image.h"

namespace raygrid {

class TextureImage {
 public:
  TextureImage() = default;
  // RGB texels, row-major from the top row; a texel's value is its sample times scale (1/255,
  // 1/65535 or 1/maxval), computed as a double exactly as a Color of the samples times scale.
  static TextureImage fromBytes(int w, int h, std::vector<std::uint8_t> rgb, double scale);
  static TextureImage fromShorts(int w, int h, std::vector<std::uint16_t> rgb, double scale);
  static TextureImage fromFloats(int w, int h, std::vector<float> rgb);
  // Bytes of texels for a w x h image of the given sample size: what a loader checks against its
  // budget before it allocates.
  static std::uint64_t bytesFor(std::int64_t w, std::int64_t h, int bytesPerSample) {
    return std::uint64_t(w) * std::uint64_t(h) * 3 * std::uint64_t(bytesPerSample);
  }

  bool empty() const { return width <= 0 || height <= 0; }
  Color at(int x, int y) const;
  std::size_t bytes() const { return m_u8.size() + 2 * m_u16.size() + 4 * m_f32.size(); }
  // Every texel as a Color (what loadImage returns).
  Image toImage() const;

  // Bilinear lookup with wrap-around at texture coordinates (s, t): (0, 0) is the bottom-left
  // of the image as displayed and (1, 1) the top-right; texel centres sit at half-integers.
  // An empty texture is white.
  Color bilinear(double s, double t) const;

  int width = 0;
  int height = 0;

 private:
  // Calls visit(samples, texel) with the stored samples and a reader of the texel at a sample
  // index in the stored format, so that a lookup of several texels chooses the format once.
  template <class Visit>
  auto withTexels(Visit&& visit) const;

  enum class Format : std::uint8_t { U8, U16, F32 };
  Format m_format = Format::U8;
  double m_scale = 1;
  std::vector<std::uint8_t> m_u8;
  std::vector<std::uint16_t> m_u16;
  std::vector<float> m_f32;
};

}  // namespace raygrid
