// Soft shadows and glossy reflection: a sphere light's unoccluded irradiance against the closed
// form, penumbrae that widen with the radius, gloss that blurs more as it grows.
#include <gtest/gtest.h>

#include <cmath>

#include "raygrid/render/camera.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

// Plane y = 0 seen from straight above; a light above it, optionally an occluding square.
SceneDesc shadowScene(double lightRadius, bool occluder) {
  SceneDesc d;
  d.materials.push_back(diffuseOnly({1, 1, 1}));
  d.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
  LightDesc l = pointLight({0, 4, 0}, {1, 1, 1}, 0, 0, 1);  // inverse-square falloff
  l.radius = lightRadius;
  d.lights.push_back(l);
  // An occluder whose edge x = 0 runs under the light, at height 2.
  if (occluder) addQuad(d, {-10, 2, -10}, {0, 2, -10}, {0, 2, 10}, {-10, 2, 10}, 0);
  return d;
}

const CameraDesc kTopCam = lookAt({0, 10, 0}, {0, 0, 0}, 0.3, {0, 0, -1});
// Below the occluder (at height 2), so that the camera sees the floor and not the occluder:
// about 0.05 world units per pixel; a penumbra is 2·radius wide on the floor (light at 4, edge at 2).
const CameraDesc kUnderCam = lookAt({0, 1.5, 0}, {0, 0, 0}, 0.6, {0, 0, -1});

RenderSettings shadowSettings(int spp) {
  RenderSettings s;
  s.width = 41;
  s.height = 41;
  s.spp = spp;
  s.filterRadius = 1e-9;  // sample the pixel centre: isolates the light integral from the filter
  return s;
}

// The occluded render divided by the unoccluded one: the fraction of the light that is visible.
Image visibility(double radius, const RenderSettings& s) {
  World shadowed = World::build(shadowScene(radius, true));
  World open = World::build(shadowScene(radius, false));
  Image a = renderImage(shadowed, kUnderCam, s);
  const Image b = renderImage(open, kUnderCam, s);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) a.pixels[i] = a.pixels[i] / b.pixels[i];
  return a;
}

// Width in pixels, along the middle row, of the region between 5 % and 95 % visibility.
int penumbraWidth(const Image& vis) {
  int width = 0;
  for (int x = 0; x < vis.width; ++x) {
    const double v = vis.at(x, vis.height / 2).x;
    width += v > 0.05 && v < 0.95;
  }
  return width;
}

TEST(SoftShadows, SphereLightGivesTheClosedFormUnoccludedIrradiance) {
  // A uniform sphere light above the horizon irradiates like a point light at its centre:
  // E = I cos θ / d². 256 stratified samples per pixel must land within 1 %.
  World w = World::build(shadowScene(1.0, false));
  const Image img = renderImage(w, kTopCam, shadowSettings(256));
  const Camera cam(kTopCam, 41, 41);
  for (int y = 0; y < 41; y += 5)
    for (int x = 0; x < 41; x += 5) {
      const Ray r = cam.pixelCentreRay(x, y);
      const Vec3 p = r.at(-r.origin.y / r.dir.y);
      const Vec3 toLight = Vec3(0, 4, 0) - p;
      const double d2 = lengthSquared(toLight);
      const double expect = (toLight.y / std::sqrt(d2)) / d2;
      EXPECT_NEAR(img.at(x, y).x, expect, 0.01 * expect) << x << "," << y;
    }
}

TEST(SoftShadows, RadiusZeroGivesTheHardShadowExactly) {
  // Radius 0, and a soft light with soft shadows switched off, are the same hard point light.
  World hard = World::build(shadowScene(0.0, true));
  const Image a = renderImage(hard, kUnderCam, shadowSettings(4));
  World soft = World::build(shadowScene(0.8, true));
  RenderSettings s = shadowSettings(4);
  s.softShadows = false;
  const Image b = renderImage(soft, kUnderCam, s);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) ASSERT_EQ(a.pixels[i], b.pixels[i]);
  EXPECT_LE(penumbraWidth(visibility(0.0, shadowSettings(4))), 1);
}

TEST(SoftShadows, PenumbraWidensWithTheRadiusAndHasNoHardEdge) {
  int previous = 0;
  for (double radius : {0.1, 0.2, 0.4}) {
    const Image vis = visibility(radius, shadowSettings(64));
    const int width = penumbraWidth(vis);
    EXPECT_GT(width, previous) << "radius " << radius;
    previous = width;
    // No hard edge: visibility changes by well under the full step between neighbours.
    for (int x = 1; x < 41; ++x) EXPECT_LT(std::abs(vis.at(x, 20).x - vis.at(x - 1, 20).x), 0.35) << radius << " " << x;
  }
  EXPECT_GE(previous, 4);
}

TEST(SoftShadows, LightRadiusOptionOverridesEveryLight) {
  RenderSettings s = shadowSettings(64);
  s.lightRadius = 0.2;
  EXPECT_GT(penumbraWidth(visibility(0.0, s)), 4);
}

// A mirror floor reflecting a sharp emissive edge on a wall: width of the blurred edge.
SceneDesc glossScene(double gloss) {
  SceneDesc d;
  MaterialDesc m = mirror({1, 1, 1});
  m.gloss = gloss;
  d.materials.push_back(m);
  d.materials.push_back(emissive({1, 1, 1}));
  d.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
  // A bright half wall at z = -5 for x < 0 (a quad), dark elsewhere.
  addQuad(d, {-20, 0, -5}, {0, 0, -5}, {0, 20, -5}, {-20, 20, -5}, 1);
  return d;
}

const CameraDesc kGlossCam = lookAt({0, 1, 0}, {0, -1, -4}, 0.25);

int edgeWidth(const Image& img) {
  int width = 0;
  for (int x = 0; x < img.width; ++x) {
    const double v = img.at(x, img.height / 2).x;
    width += v > 0.05 && v < 0.95;
  }
  return width;
}

TEST(Gloss, GlossZeroMatchesTheMirrorExactly) {
  World mirrorWorld = World::build(glossScene(0.0));
  World glossWorld = World::build(glossScene(0.3));
  RenderSettings s = shadowSettings(4);
  const Image a = renderImage(mirrorWorld, kGlossCam, s);
  s.glossy = false;  // the viewer's O key: gloss treated as 0
  const Image b = renderImage(glossWorld, kGlossCam, s);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) ASSERT_EQ(a.pixels[i], b.pixels[i]);
  EXPECT_LE(edgeWidth(a), 1);
}

TEST(Gloss, ReflectionOfASharpEdgeBlursMoreAsGlossGrows) {
  int previous = 0;
  for (double g : {0.05, 0.15, 0.4}) {
    World w = World::build(glossScene(g));
    const Image img = renderImage(w, kGlossCam, shadowSettings(64));
    const int width = edgeWidth(img);
    EXPECT_GT(width, previous) << "gloss " << g;
    previous = width;
  }
}

TEST(Gloss, GlossOptionOverridesReflectiveMaterials) {
  World w = World::build(glossScene(0.0));
  RenderSettings s = shadowSettings(64);
  s.gloss = 0.3;
  EXPECT_GT(edgeWidth(renderImage(w, kGlossCam, s)), 2);
}

}  // namespace
