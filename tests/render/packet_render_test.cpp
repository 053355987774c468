// Packets in the renderer: a 4×4 block's eye rays, then its whole ray trees level by level
// (reflection, refraction and glossy rays 16 at a time, shadow rays per light 16 at a time),
// give the image of one ray at a time, byte for byte, with glass or without, any threads.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <utility>

#include "raygrid/render/camera.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

RenderSettings smallFrame(int spp, Aov aov = Aov::Color) {
  RenderSettings s;
  s.width = 61;  // partial tiles and partial packets
  s.height = 37;
  s.spp = spp;
  s.aov = aov;
  return s;
}

RenderedFile render(const std::string& path, RenderSettings s, bool packets, int threads) {
  s.packets = packets;
  s.threads = threads;
  return renderFile(path, s);
}

void expectSameWithAndWithoutPackets(const std::string& path, const RenderSettings& s) {
  const RenderedFile singles = render(path, s, false, 1);
  const RenderedFile packets = render(path, s, true, 1);
  EXPECT_TRUE(sameBytes(singles.image, packets.image)) << path;
  for (int k = 0; k < int(RayKind::Count); ++k) EXPECT_EQ(singles.stats.rays[k], packets.stats.rays[k]) << path;
  EXPECT_TRUE(sameBytes(packets.image, render(path, s, true, 2).image)) << path;
  EXPECT_TRUE(sameBytes(packets.image, render(path, s, true, 0).image)) << path;
}

std::string defaultScene() { return std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray"; }

// Two mirrors facing each other over a lit floor, a diffuse and a glossy sphere between them,
// nothing transmissive: trees of reflections as deep as maxDepth, their shadow rays answered
// by occluded8/occluded16.
SceneDesc hallOfMirrors() {
  SceneDesc d;
  d.ambient = {0.05, 0.05, 0.05};
  d.background = {0.1, 0.2, 0.3};
  d.materials.push_back(diffuseOnly({0.6, 0.6, 0.5}));
  d.materials.push_back(mirror({0.85, 0.85, 0.9}));
  MaterialDesc glossy = mirror({0.5, 0.4, 0.3});
  glossy.diffuse = {0.3, 0.2, 0.1};
  glossy.gloss = 0.15;
  d.materials.push_back(glossy);
  d.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
  d.planes.push_back(PlaneDesc{{-3, 0, 0}, {1, 0, 0}, 1});
  d.planes.push_back(PlaneDesc{{3, 0, 0}, {-1, 0, 0}, 1});
  d.spheres.push_back(SphereDesc{{-0.8, 0.7, 0}, 0.7, 0});
  d.spheres.push_back(SphereDesc{{1.0, 0.6, -0.8}, 0.6, 2});
  addQuad(d, {-1, 0, -2.5}, {1, 0, -2.5}, {1, 1.5, -2.5}, {-1, 1.5, -2.5}, 0);
  LightDesc l = pointLight({0.5, 4, 2}, {0.8, 0.8, 0.7});
  l.radius = 0.4;
  d.lights.push_back(l);
  d.lights.push_back(pointLight({-2, 2.5, 3}, {0.3, 0.3, 0.4}));
  return d;
}

const CameraDesc kHallCam = lookAt({0.3, 1.4, 5}, {0, 0.6, 0}, 0.6);

}  // namespace

TEST(PacketRender, DefaultSceneWithGlassIsTheSameBytes) {
  // Mirror, glass and glossy spheres, a reflective floor: the trees below the eye rays are most
  // of the frame's rays.
  expectSameWithAndWithoutPackets(defaultScene(), smallFrame(2));
}

TEST(PacketRender, SeveralShadowAndGlossyRaysPerHitAreTheSameBytes) {
  RenderSettings s = smallFrame(1);
  s.shadowRaysPerLight = 3;  // soft shadows: full packets of 16 toward each light
  s.glossyRaysPerHit = 4;
  s.maxDepth = 7;
  expectSameWithAndWithoutPackets(defaultScene(), s);
}

TEST(PacketRender, NearestFirstShadowsAcrossGlassAreTheSameBytes) {
  // No packet answers these shadow rays: each is traced when its turn comes, and the trees
  // around them still go as packets.
  RenderSettings s = smallFrame(1);
  s.anyHitShadows = false;
  expectSameWithAndWithoutPackets(defaultScene(), s);
}

TEST(PacketRender, SceneWithoutGlassIsTheSameBytes) {
  expectSameWithAndWithoutPackets(std::string(RAYGRID_SHARED_SCENES) + "/spd/balls_size3.nff", smallFrame(1));
}

TEST(PacketRender, DeepMirrorTreesWithoutGlassAreTheSameBytes) {
  const World w = World::build(hallOfMirrors());
  RenderSettings s = smallFrame(2);
  s.maxDepth = 9;
  s.threads = 1;
  const Image singles = renderImage(w, kHallCam, s);
  s.packets = true;
  const Image packets = renderImage(w, kHallCam, s);
  EXPECT_TRUE(sameBytes(singles, packets));
  s.threads = 2;
  EXPECT_TRUE(sameBytes(packets, renderImage(w, kHallCam, s)));
  // The mirrors matter: without their reflections the picture is another one.
  s.maxDepth = 0;
  EXPECT_FALSE(sameBytes(packets, renderImage(w, kHallCam, s)));
}

TEST(PacketRender, DepthIsTheSameBytes) {
  expectSameWithAndWithoutPackets(std::string(RAYGRID_SHARED_SCENES) + "/spd/teapot_size6.nff",
                                  smallFrame(1, Aov::Depth));
}

TEST(PacketRender, RestartMidTileLeavesNothingOfTheOldFrame) {
  // The hall seen through a red filter, then after a restart without it: a tile of the old frame
  // dropped half traced must not reach the new film. Each restart comes while trees are queued.
  SceneDesc red = hallOfMirrors();
  for (auto& m : red.materials) {
    m.diffuse = {m.diffuse.x, 0, 0};
    m.specular = {m.specular.x, 0, 0};
  }
  red.ambient = {0.05, 0, 0};
  red.background = {0.1, 0, 0};
  for (auto& l : red.lights) l.diffuse = l.specular = {l.diffuse.x, 0, 0};
  SceneDesc green = red;
  for (auto& m : green.materials) {
    std::swap(m.diffuse.x, m.diffuse.y);
    std::swap(m.specular.x, m.specular.y);
  }
  green.ambient = {0, 0.05, 0};
  green.background = {0, 0.1, 0};
  for (auto& l : green.lights) l.diffuse = l.specular = {0, l.diffuse.x, 0};
  const World redWorld = World::build(red), greenWorld = World::build(green);
  RenderSettings s = smallFrame(16);
  s.maxDepth = 9;
  s.packets = true;
  s.threads = 2;
  const Camera cam(kHallCam, s.width, s.height);
  Renderer r(redWorld, s);
  for (int round = 0; round < 3; ++round) {
    r.start(cam);
    for (int i = 0; i < 2000 && r.progress().raysTraced == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_GT(r.progress().raysTraced, 0u);
    r.stop();  // mid-frame, mid-tile
    ASSERT_FALSE(r.progress().finished);
  }
  r.setWorld(greenWorld);
  r.start(cam);
  r.wait();
  ASSERT_TRUE(r.progress().finished);
  const Image image = r.snapshot();
  double greenSum = 0;
  for (const auto& p : image.pixels) {
    ASSERT_EQ(p.x, 0.0);
    greenSum += p.y;
  }
  EXPECT_GT(greenSum, 0.0);
  // And the frame is the one a render without any restart gives.
  EXPECT_TRUE(sameBytes(image, renderImage(greenWorld, kHallCam, s)));
}
