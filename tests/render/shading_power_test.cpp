// Integer shading exponents by repeated squaring: within a few ulps of pow, pow itself for the
// rest; texture coordinates left out of an untextured surface point only when asked.
#include <gtest/gtest.h>

#include <cmath>

#include "raygrid/accel/world.h"
#include "raygrid/render/shading_power.h"

using namespace raygrid;

TEST(ShadingPower, IntegerExponentsAgreeWithPowToAFewUlps) {
  for (double e : {0.0, 1.0, 2.0, 3.0, 4.0, 7.0, 30.0, 40.0, 60.0, 120.0, 300.0, 1000.0, 1e6})
    for (double x = 0.0; x <= 1.0; x += 1.0 / 257) {
      const double expected = std::pow(x, e);
      const double got = shadingPower(x, e);
      if (expected < 1e-140) {
        EXPECT_LT(got, 1e-140) << x << "^" << e;
        continue;
      }
      EXPECT_NEAR(got, expected, expected * (e + 2) * 0x1p-52) << x << "^" << e;
    }
}

TEST(ShadingPower, OtherExponentsArePowItself) {
  for (double e : {0.5, 2.25, 30.5, 1e7 + 0.5, 3e6})
    for (double x : {0.1, 0.5, 0.999}) EXPECT_EQ(shadingPower(x, e), std::pow(x, e));
}

namespace {

// Material 0 plain, material 1 with a 2×2 texture.
SceneDesc plainAndTextured() {
  SceneDesc desc;
  MaterialDesc plain, textured;
  textured.texture = 0;
  desc.materials = {plain, textured};
  TextureDesc tex;
  tex.image = TextureImage::fromBytes(2, 2, std::vector<std::uint8_t>(12, 0), 1.0 / 255.0);
  desc.textures.push_back(tex);
  return desc;
}

// The surface point of r's nearest hit, with every texture coordinate and only when textured.
struct BothWays {
  SurfacePoint always, lazy;
};
BothWays surfaceBothWays(const World& world, const Ray& r) {
  const auto h = world.intersect(r, kInfinity);
  EXPECT_TRUE(h);
  if (!h) return {};
  return {world.surface(r, *h), world.surface(r, *h, World::SurfaceUv::WhenTextured)};
}

}  // namespace

TEST(SurfaceUv, UntexturedSpheresAndPlanesSkipTheirCoordinatesOnlyWhenAsked) {
  SceneDesc desc = plainAndTextured();
  desc.spheres.push_back(SphereDesc{{0, 0, 0}, 1, 0, false, {}});
  desc.spheres.push_back(SphereDesc{{5, 0, 0}, 1, 1, false, {}});
  const World world = World::build(desc);
  for (int i = 0; i < 2; ++i) {
    const auto [always, lazy] = surfaceBothWays(world, Ray{{5.0 * i, 0.3, 5}, {0, 0, -1}});
    EXPECT_TRUE(always.hasUv);
    EXPECT_EQ(lazy.hasUv, i == 1);
    if (i == 1) {
      EXPECT_EQ(lazy.uv.x, always.uv.x);
      EXPECT_EQ(lazy.uv.y, always.uv.y);
    }
    EXPECT_EQ(lazy.p.x, always.p.x);
    EXPECT_EQ(lazy.ng.z, always.ng.z);
  }
}

TEST(SurfaceUv, UntexturedTrianglesSkipTheirTextureScaleOnlyWhenAsked) {
  SceneDesc desc = plainAndTextured();
  for (int i = 0; i < 2; ++i) {
    TriangleDesc t;
    t.material = i;
    t.hasUv = true;
    const double x = 5.0 * i;
    t.v[0].position = {x - 1, -1, 0}, t.v[1].position = {x + 1, -1, 0}, t.v[2].position = {x, 1, 0};
    t.v[0].uv = {0, 0}, t.v[1].uv = {1, 0}, t.v[2].uv = {0.5, 1};
    desc.triangles.push_back(t);
  }
  const World world = World::build(desc);
  for (int i = 0; i < 2; ++i) {
    const auto [always, lazy] = surfaceBothWays(world, Ray{{5.0 * i, 0.1, 5}, {0, 0, -1}});
    EXPECT_NEAR(always.uvPerUnit, 0.5, 1e-15);  // texture area 1/2 over world area 2
    EXPECT_EQ(lazy.uvPerUnit, i == 1 ? always.uvPerUnit : 0.0);
    EXPECT_EQ(lazy.uv.x, always.uv.x);
    EXPECT_EQ(lazy.offsetScale, always.offsetScale);
  }
}
