// Textures repeat: a bilinear lookup any whole number of periods away, on either side, reads the
// same texels with the same weights, for power-of-two sizes and others alike.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "raygrid/scene/texture_image.h"

using namespace raygrid;

namespace {

TextureImage noise(int w, int h) {
  std::vector<std::uint8_t> rgb;
  std::uint32_t x = 12345;
  for (int i = 0; i < 3 * w * h; ++i) {
    x = x * 1664525u + 1013904223u;
    rgb.push_back(std::uint8_t(x >> 24));
  }
  return TextureImage::fromBytes(w, h, std::move(rgb), 1.0 / 255.0);
}

}  // namespace

TEST(TextureWrap, WholePeriodsAwayGiveTheSameLookup) {
  for (const auto& [w, h] : {std::pair{64, 64}, std::pair{5, 3}, std::pair{1, 1}, std::pair{6, 16}}) {
    const TextureImage image = noise(w, h);
    // Dyadic coordinates: s·w and (s + k)·w differ by an integer exactly, so only the wrap of
    // the texel index can tell the lookups apart. The edges' half texels included.
    for (const double s : {0.0, 0.0078125, 0.3125, 0.5, 0.9921875})
      for (const double t : {0.0, 0.125, 0.6875, 0.99609375}) {
        const Color home = image.bilinear(s, t);
        for (int k = -5; k <= 5; ++k) {
          EXPECT_EQ(image.bilinear(s + k, t), home) << w << "x" << h << " s " << s << " + " << k;
          EXPECT_EQ(image.bilinear(s, t - k), home) << w << "x" << h << " t " << t << " - " << k;
        }
      }
  }
}
