// Filtered textures: the mip map's levels and trilinear lookups, and a distant checker floor
// that reaches its mean grey with fewer samples through them than through bilinear lookups.
#include <gtest/gtest.h>

#include <cmath>

#include "raygrid/render/camera.h"
#include "raygrid/scene/mip_map.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

// One-texel checks of 0 and 1: the mean is 0.5.
TextureImage checker(int n) {
  std::vector<std::uint8_t> rgb(std::size_t(n) * std::size_t(n) * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(std::size_t(y) * std::size_t(n) + std::size_t(x)) * 3 + std::size_t(c)] = (x + y) % 2 == 0 ? 255 : 0;
  return TextureImage::fromBytes(n, n, std::move(rgb), 1.0 / 255.0);
}

TEST(MipMap, LevelsHalveDownToOneTexelThatHoldsTheMean) {
  const MipMap mip(checker(8));
  ASSERT_EQ(mip.levelCount(), 4);  // 8, 4, 2, 1
  EXPECT_EQ(mip.level(1).width, 4);
  EXPECT_EQ(mip.level(3).width, 1);
  EXPECT_EQ(mip.level(3).at(0, 0), Color(0.5));
  EXPECT_EQ(mip.level(1).at(2, 1), Color(0.5));  // every 2x2 block of a checker averages grey
  // Odd sizes round up and wrap: a 3x1 image of 0, 1, 0 becomes 2x1 ((0 + 1) / 2, (0 + 0) / 2).
  const MipMap m(TextureImage::fromBytes(3, 1, {0, 0, 0, 255, 255, 255, 0, 0, 0}, 1.0 / 255.0));
  ASSERT_EQ(m.levelCount(), 3);
  EXPECT_EQ(m.level(1).at(0, 0), Color(0.5));
  EXPECT_EQ(m.level(1).at(1, 0), Color(0.0));  // texels 2 and 0 (wrapped)
}

TEST(MipMap, TrilinearIsBilinearForSmallFootprintsAndTheMeanForLargeOnes) {
  const TextureImage base = checker(8);
  const MipMap mip(base);
  for (double s : {0.1, 0.37, 0.9}) {
    EXPECT_EQ(mip.trilinear(s, 0.3, 1e-4), base.bilinear(s, 0.3));
    EXPECT_EQ(mip.trilinear(s, 0.3, 4.0), Color(0.5));
  }
  // Between levels the lookup blends them: at 1.5 texels of level 0 it is between 0 and 1.
  const Color mid = mip.trilinear(1.0 / 16, 1.0 / 16, 1.5 / 8);
  const Color l0 = mip.level(0).bilinear(1.0 / 16, 1.0 / 16), l1 = mip.level(1).bilinear(1.0 / 16, 1.0 / 16);
  EXPECT_GT(std::abs(mid.x - l0.x) + std::abs(mid.x - l1.x), 0);
  EXPECT_NEAR(mid.x, l0.x + (l1.x - l0.x) * std::log2(1.5), 1e-12);
}

// A floor y = 0 with the checker repeated every unit (64 checks a unit), emitting its texture,
// seen from one unit above so that most of the picture is floor far away.
struct Floor {
  World world;
  CameraDesc camera = lookAt({0, 1, 0}, {0, 0, -12}, 0.35);
  Floor() {
    SceneDesc s;
    s.textures.push_back(TextureDesc{"checker", checker(64)});
    MaterialDesc m = emissive({1, 1, 1});
    m.texture = 0;
    s.materials.push_back(m);
    s.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
    world = World::build(s);
  }
};

// RMS distance from the mean grey over the pixels that see the floor 6 to 60 units away.
double distantError(const Floor& f, TextureFilter filter, int spp) {
  RenderSettings s;
  s.width = 64;
  s.height = 48;
  s.spp = spp;
  s.textureFilter = filter;
  const Image image = renderImage(f.world, f.camera, s);
  const Camera cam(f.camera, s.width, s.height);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Ray r = cam.pixelCentreRay(x, y);
      if (r.dir.y >= 0) continue;
      const double t = -r.origin.y / r.dir.y;
      if (t < 6 || t > 60) continue;
      const double e = image.at(x, y).x - 0.5;
      sum += e * e;
      ++n;
    }
  EXPECT_GT(n, 200);
  return std::sqrt(sum / n);
}

TEST(TextureFilter, ADistantCheckerReachesItsMeanGreyWithFewerSamples) {
  const Floor f;
  const double trilinear1 = distantError(f, TextureFilter::Trilinear, 1);
  const double bilinear1 = distantError(f, TextureFilter::Bilinear, 1);
  const double bilinear16 = distantError(f, TextureFilter::Bilinear, 16);
  std::printf("distant checker, RMS from grey: bilinear 1 spp %.4f, 16 spp %.4f; trilinear 1 spp %.4f\n", bilinear1,
              bilinear16, trilinear1);
  EXPECT_GT(bilinear1, 0.15);  // grainy: checks of 0 and 1 picked at random
  EXPECT_LT(trilinear1, 0.05);
  EXPECT_LT(trilinear1, bilinear16);  // one filtered sample beats sixteen unfiltered ones
}

}  // namespace
