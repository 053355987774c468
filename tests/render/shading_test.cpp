// Shading against closed forms: Lambert under a point light, attenuation, the spot cone,
// ambient and emission, texture modulation, mirror reflection and refraction.
#include <gtest/gtest.h>

#include <cmath>

#include "raygrid/render/camera.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

// A plane y = 0 seen from above by a camera looking straight down; one pixel-centre sample.
struct PlaneRig {
  SceneDesc desc;
  CameraDesc cam = lookAt({0, 10, 0}, {0, 0, 0}, 0.3, {0, 0, -1});
  RenderSettings settings;
  PlaneRig() {
    desc.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
    desc.materials.push_back(diffuseOnly({0.5, 0.25, 1.0}));
    settings.width = settings.height = 9;
    settings.spp = 1;
    settings.threads = 1;
  }
  // Where the centre ray of pixel (x, y) meets the plane.
  Vec3 hitPoint(int x, int y) const {
    const Camera c(cam, settings.width, settings.height);
    const Ray r = c.pixelCentreRay(x, y);
    return r.at(-r.origin.y / r.dir.y);
  }
};

TEST(Shading, LambertianPlaneUnderPointLightMatchesCosineLaw) {
  PlaneRig rig;
  const Vec3 lp{1.5, 3, -0.5};
  rig.desc.lights.push_back(pointLight(lp, {0.8, 0.6, 0.4}));
  World w = World::build(rig.desc);
  const Image img = renderImage(w, rig.cam, rig.settings);
  for (int y = 0; y < 9; y += 2)
    for (int x = 0; x < 9; x += 2) {
      const Vec3 p = rig.hitPoint(x, y);
      const double cosTheta = dot(normalize(lp - p), Vec3(0, 1, 0));
      const Color expect = Color(0.5, 0.25, 1.0) * Color(0.8, 0.6, 0.4) * cosTheta;
      const Color got = img.at(x, y);
      EXPECT_NEAR(got.x, expect.x, 1e-9) << x << "," << y;
      EXPECT_NEAR(got.y, expect.y, 1e-9);
      EXPECT_NEAR(got.z, expect.z, 1e-9);
    }
}

TEST(Shading, PointLightAttenuationFollowsConstantLinearQuadratic) {
  PlaneRig rig;
  const Vec3 lp{0, 2, 0};
  rig.desc.lights.push_back(pointLight(lp, {1, 1, 1}, 0.5, 0.25, 0.125));
  World w = World::build(rig.desc);
  const Image img = renderImage(w, rig.cam, rig.settings);
  for (int x = 0; x < 9; ++x) {
    const Vec3 p = rig.hitPoint(x, 4);
    const double d = length(lp - p);
    const double expect = 0.5 * (lp.y / d) / (0.5 + 0.25 * d + 0.125 * d * d);
    EXPECT_NEAR(img.at(x, 4).x, expect, 1e-9);
  }
}

TEST(Shading, SpotLightIsZeroOutsideItsConeAndFollowsTheDropOffInside) {
  PlaneRig rig;
  LightDesc spot = pointLight({0, 2, 0}, {1, 1, 1});
  spot.kind = LightKind::Spot;
  spot.direction = {0, -1, 0};
  spot.spotCutoff = 0.5;  // radians
  spot.spotDropoff = 3;
  rig.desc.lights.push_back(spot);
  rig.settings.width = rig.settings.height = 31;
  World w = World::build(rig.desc);
  const Image img = renderImage(w, rig.cam, rig.settings);
  int inside = 0, outside = 0;
  for (int x = 0; x < 31; ++x) {
    const Vec3 p = rig.hitPoint(x, 15);
    const Vec3 l = normalize(spot.position - p);
    const double cosAxis = dot(-l, spot.direction);
    const double expect = cosAxis < std::cos(spot.spotCutoff) ? 0.0 : 0.5 * l.y * std::pow(cosAxis, 3);
    EXPECT_NEAR(img.at(x, 15).x, expect, 1e-9) << x;
    (expect == 0 ? outside : inside)++;
  }
  EXPECT_GT(inside, 3);
  EXPECT_GT(outside, 3);
}

TEST(Shading, AmbientAndEmissionAddWithoutLights) {
  PlaneRig rig;
  rig.desc.materials[0].ambient = {0.5, 0.5, 0.5};
  rig.desc.materials[0].emissive = {0.1, 0.2, 0.3};
  rig.desc.ambient = {0.4, 0.2, 0.0};
  World w = World::build(rig.desc);
  const Image img = renderImage(w, rig.cam, rig.settings);
  EXPECT_NEAR(img.at(4, 4).x, 0.1 + 0.2, 1e-12);
  EXPECT_NEAR(img.at(4, 4).y, 0.2 + 0.1, 1e-12);
  EXPECT_NEAR(img.at(4, 4).z, 0.3, 1e-12);
}

TEST(Shading, MissesShowTheBackground) {
  SceneDesc desc;
  desc.background = {0.3, 0.6, 0.9};
  World w = World::build(desc);
  RenderSettings s;
  s.width = s.height = 4;
  s.spp = 4;
  const Image img = renderImage(w, lookAt({0, 0, 5}, {0, 0, 0}, 0.5), s);
  // Σ w·c / Σ w equals c up to rounding.
  for (const auto& p : img.pixels) {
    EXPECT_NEAR(p.x, 0.3, 1e-12);
    EXPECT_NEAR(p.y, 0.6, 1e-12);
    EXPECT_NEAR(p.z, 0.9, 1e-12);
  }
}

TEST(Shading, TextureModulatesTheWholeColour) {
  // An emissive quad with a 2x1 texture (red left, green right): the colour is emission × texel.
  SceneDesc desc;
  MaterialDesc m = emissive({1, 1, 1});
  m.texture = 0;
  desc.materials.push_back(m);
  TextureDesc tex;
  tex.image = TextureImage::fromBytes(2, 1, {255, 0, 0, 0, 255, 0}, 1.0 / 255.0);
  desc.textures.push_back(tex);
  addQuad(desc, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 0);
  World w = World::build(desc);
  RenderSettings s;
  s.width = 16;
  s.height = 16;
  s.spp = 1;
  // Frame the quad exactly: tan(half) = 1/5 at distance 5.
  const Image img = renderImage(w, lookAt({0, 0, 5}, {0, 0, 0}, std::atan(0.2)), s);
  // The quad fills the image, so s = (x + 0.5) / 16. Texel centres sit at s = 0.25 (red) and
  // 0.75 (green); bilinear weights fall off linearly from them, wrapping around.
  const Color left = img.at(4, 8), right = img.at(12, 8);
  EXPECT_NEAR(left.x, 1.0 - std::abs(4.5 / 16.0 - 0.25) * 2, 1e-9);
  EXPECT_NEAR(right.y, 1.0 - std::abs(12.5 / 16.0 - 0.75) * 2, 1e-9);
  EXPECT_NEAR(left.z, 0.0, 1e-12);
}

TEST(Shading, MirrorReflectsWhatIsBehindTheCamera) {
  // A mirror plane facing the camera reflects an emissive plane behind the camera.
  SceneDesc desc;
  desc.materials.push_back(mirror({0.5, 0.5, 0.5}));
  desc.materials.push_back(emissive({0.2, 0.4, 0.8}));
  desc.planes.push_back(PlaneDesc{{0, 0, -2}, {0, 0, 1}, 0});
  desc.planes.push_back(PlaneDesc{{0, 0, 10}, {0, 0, -1}, 1});
  World w = World::build(desc);
  RenderSettings s;
  s.width = s.height = 5;
  s.spp = 1;
  const Image img = renderImage(w, lookAt({0, 0, 0}, {0, 0, -1}, 0.4), s);
  // The camera sees the mirror; the emissive plane lies behind the camera (never seen directly).
  EXPECT_NEAR(img.at(2, 2).x, 0.1, 1e-12);
  EXPECT_NEAR(img.at(2, 2).z, 0.4, 1e-12);
}

TEST(Shading, RefractionThroughASlabKeepsTheDirectionAndTransmission) {
  // Two parallel glass faces: the ray bends in and bends back out, so an emissive plane behind
  // the slab appears at the same place, scaled by transmission twice.
  SceneDesc desc;
  MaterialDesc glass;
  glass.ambient = glass.diffuse = glass.specular = {};
  glass.transmission = {0.5, 0.5, 0.5};
  glass.ior = 1.5;
  desc.materials.push_back(glass);
  desc.materials.push_back(emissive({1, 1, 1}));
  desc.planes.push_back(PlaneDesc{{0, 0, -1}, {0, 0, 1}, 0});
  desc.planes.push_back(PlaneDesc{{0, 0, -2}, {0, 0, -1}, 0});
  desc.planes.push_back(PlaneDesc{{0, 0, -5}, {0, 0, 1}, 1});
  World w = World::build(desc);
  RenderSettings s;
  s.width = s.height = 3;
  s.spp = 1;
  const Image img = renderImage(w, lookAt({0, 0, 0}, {0, 0, -1}, 0.3), s);
  for (const auto& p : img.pixels) EXPECT_NEAR(p.x, 0.25, 1e-12);
}

TEST(Shading, TotalInternalReflectionReflects) {
  // Inside glass (ior 1.5) looking at the surface at 60° from the normal (> 41.8° critical):
  // nothing leaves; the ray reflects onto an emissive plane inside.
  SceneDesc desc;
  MaterialDesc glass;
  glass.ambient = glass.diffuse = glass.specular = {};
  glass.transmission = {1, 1, 1};
  glass.ior = 1.5;
  desc.materials.push_back(glass);
  desc.materials.push_back(emissive({0, 1, 0}));  // outside, above the surface
  desc.materials.push_back(emissive({1, 0, 0}));  // inside, where the reflection lands
  desc.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
  desc.planes.push_back(PlaneDesc{{0, 5, 0}, {0, -1, 0}, 1});
  desc.planes.push_back(PlaneDesc{{10, 0, 0}, {-1, 0, 0}, 2});
  World w = World::build(desc);
  RenderSettings s;
  s.width = s.height = 1;
  s.spp = 1;
  const double a = 60 * 3.14159265358979 / 180;
  const Image img = renderImage(w, lookAt({0, -1, 0}, {std::sin(a), -1 + std::cos(a), 0}, 0.01), s);
  EXPECT_NEAR(img.at(0, 0).x, 1.0, 1e-12);
  EXPECT_NEAR(img.at(0, 0).y, 0.0, 1e-12);
}

}  // namespace
