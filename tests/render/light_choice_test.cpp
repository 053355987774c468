// One light picked per hit (--light-sampling one) against shadow rays to every light: the same
// image on average, a shadow ray or fewer per hit, and still the same bytes for any thread count
// and with packets on or off.
#include <gtest/gtest.h>

#include <array>

#include "scene_builders.h"

namespace raygrid::test {
namespace {

RenderSettings smallFrame(LightSampling sampling, int size, int spp) {
  RenderSettings s;
  s.width = s.height = size;
  s.spp = spp;
  s.lightSampling = sampling;
  s.threads = 2;
  return s;
}

// The mean colour of each quarter of the image.
std::array<Color, 4> quarterMeans(const Image& img) {
  std::array<Color, 4> mean{};
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) mean[(y * 2 / img.height) * 2 + x * 2 / img.width] += img.at(x, y);
  for (Color& m : mean) m = m / (img.width * img.height / 4.0);
  return mean;
}

TEST(LightChoice, OneLightAHitGivesTheSameImageOnAverage) {
  // The default scene: four lights (two soft point lights, a spot, a directional one), glass,
  // mirrors, a textured backdrop. 64 samples a pixel over 48² pixels: each quarter's mean rests
  // on 37 k samples.
  const RenderedFile all = renderFile(defaultScenePath(), smallFrame(LightSampling::All, 48, 64));
  const RenderedFile one = renderFile(defaultScenePath(), smallFrame(LightSampling::One, 48, 64));
  const auto a = quarterMeans(all.image), o = quarterMeans(one.image);
  for (int q = 0; q < 4; ++q)
    for (int c = 0; c < 3; ++c) {
      const double ref = a[std::size_t(q)][c];
      ASSERT_GT(ref, 0.02) << "quarter " << q;
      EXPECT_NEAR(o[std::size_t(q)][c] / ref, 1.0, 0.01) << "quarter " << q << " channel " << c;
    }
  // And with far fewer shadow rays: at most one a shading point, where every light sends one.
  const auto shadow = [](const RenderStats& s) { return s.rays[int(RayKind::Shadow)]; };
  const std::uint64_t hits = one.stats.totalRays() - shadow(one.stats);
  EXPECT_LE(shadow(one.stats), hits);
  EXPECT_LT(shadow(one.stats) * 2, shadow(all.stats));
}

TEST(LightChoice, ALightThatCannotLightThePointIsNeverPicked) {
  // Two lights over a floor, one of them below it: every shadow ray goes to the one above, and
  // the image is the one that light alone gives.
  SceneDesc scene;
  scene.materials.push_back(diffuseOnly({0.8, 0.8, 0.8}));
  addQuad(scene, {-4, 0, -4}, {4, 0, -4}, {4, 0, 4}, {-4, 0, 4}, 0);
  scene.lights.push_back(pointLight({0, 3, 0}, {0.9, 0.8, 0.7}));
  scene.lights.push_back(pointLight({0, -3, 0}, {0.5, 0.5, 0.5}));
  const World both = World::build(scene);
  scene.lights.pop_back();
  const World above = World::build(scene);
  const CameraDesc cam = lookAt({0, 5, 6}, {0, 0, 0}, 0.5);
  const RenderSettings s = smallFrame(LightSampling::One, 24, 4);
  EXPECT_TRUE(sameBytes(renderImage(both, cam, s), renderImage(above, cam, s)));
}

TEST(LightChoice, TheLightPickedPastTheKeptViewsIsLookedAtAgain) {
  // The views of the first 32 lights are kept from the estimate; a light after them is looked
  // at again when picked. Forty lights below the floor and one above, last: the image is the
  // one that light alone gives, and it is not black.
  SceneDesc scene;
  scene.materials.push_back(diffuseOnly({0.8, 0.8, 0.8}));
  addQuad(scene, {-4, 0, -4}, {4, 0, -4}, {4, 0, 4}, {-4, 0, 4}, 0);
  for (int i = 0; i < 40; ++i) scene.lights.push_back(pointLight({0.1 * i, -3, 0}, {0.5, 0.5, 0.5}));
  scene.lights.push_back(pointLight({0, 3, 0}, {0.9, 0.8, 0.7}));
  const World many = World::build(scene);
  scene.lights.erase(scene.lights.begin(), scene.lights.end() - 1);
  const World last = World::build(scene);
  const CameraDesc cam = lookAt({0, 5, 6}, {0, 0, 0}, 0.5);
  const RenderSettings s = smallFrame(LightSampling::One, 24, 4);
  const Image alone = renderImage(last, cam, s);
  EXPECT_GT(maxComponent(alone.at(12, 12)), 0.1);
  EXPECT_TRUE(sameBytes(renderImage(many, cam, s), alone));
}

TEST(LightChoice, SameBytesForAnyThreadCountAndWithPacketsOnOrOff) {
  RenderSettings s = smallFrame(LightSampling::One, 40, 2);
  s.threads = 1;
  s.packets = false;
  const Image reference = renderFile(defaultScenePath(), s).image;
  for (const int threads : {1, 2, 3})
    for (const bool packets : {false, true}) {
      s.threads = threads;
      s.packets = packets;
      EXPECT_TRUE(sameBytes(renderFile(defaultScenePath(), s).image, reference))
          << threads << " threads, packets " << packets;
    }
  // And the picks differ from every light's rays: the test renders what it means to.
  EXPECT_FALSE(sameBytes(renderFile(defaultScenePath(), smallFrame(LightSampling::All, 40, 2)).image, reference));
}

}  // namespace
}  // namespace raygrid::test
