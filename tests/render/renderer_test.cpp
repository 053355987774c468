// The renderer as a whole: identical images for any thread count, flushes that leave nothing of
// the old frame, progressive passes normalized by finished weight, and offsets free of acne.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "raygrid/render/camera.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

// Spheres over a lit plane with soft shadows, gloss and glass: every ray kind is exercised.
SceneDesc busyScene() {
  SceneDesc d;
  d.materials.push_back(diffuseOnly({0.7, 0.7, 0.7}));
  MaterialDesc glossy = mirror({0.6, 0.6, 0.6});
  glossy.gloss = 0.2;
  glossy.diffuse = {0.2, 0.1, 0.1};
  d.materials.push_back(glossy);
  MaterialDesc glass;
  glass.diffuse = {};
  glass.ambient = {};
  glass.specular = {0.1, 0.1, 0.1};
  glass.transmission = {0.8, 0.8, 0.8};
  glass.ior = 1.5;
  d.materials.push_back(glass);
  d.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
  d.spheres.push_back(SphereDesc{{-1, 1, 0}, 1, 1});
  d.spheres.push_back(SphereDesc{{1.2, 0.8, 0.5}, 0.8, 2});
  LightDesc l = pointLight({2, 5, 3}, {0.8, 0.8, 0.8});
  l.radius = 0.5;
  d.lights.push_back(l);
  d.lights.push_back(pointLight({-4, 3, 2}, {0.3, 0.3, 0.4}));
  d.ambient = {0.1, 0.1, 0.1};
  d.background = {0.1, 0.2, 0.3};
  return d;
}

const CameraDesc kBusyCam = lookAt({0, 2, 6}, {0, 0.8, 0}, 0.5);

TEST(Renderer, ImageIsBitIdenticalForOneTwoAndAllThreads) {
  World w = World::build(busyScene());
  RenderSettings s;
  s.width = 48;
  s.height = 40;
  s.spp = 8;
  s.seed = 7;
  s.threads = 1;
  const Image one = renderImage(w, kBusyCam, s);
  s.threads = 2;
  const Image two = renderImage(w, kBusyCam, s);
  s.threads = 0;
  const Image all = renderImage(w, kBusyCam, s);
  ASSERT_EQ(one.pixels.size(), two.pixels.size());
  for (std::size_t i = 0; i < one.pixels.size(); ++i) {
    ASSERT_EQ(one.pixels[i], two.pixels[i]) << "pixel " << i;
    ASSERT_EQ(one.pixels[i], all.pixels[i]) << "pixel " << i;
  }
  // And the seed matters: a different seed gives a different (noisy) image.
  s.seed = 8;
  const Image other = renderImage(w, kBusyCam, s);
  int differ = 0;
  for (std::size_t i = 0; i < one.pixels.size(); ++i) differ += one.pixels[i] != other.pixels[i];
  EXPECT_GT(differ, int(one.pixels.size() / 10));
}

TEST(Renderer, FlushFromAnotherThreadLeavesNothingOfTheOldFrame) {
  // Looking one way sees only red emission; the other way only green. After a restart towards
  // green, no pixel may hold any red.
  SceneDesc d;
  d.materials.push_back(emissive({1, 0, 0}));
  d.materials.push_back(emissive({0, 1, 0}));
  d.planes.push_back(PlaneDesc{{0, 0, -5}, {0, 0, 1}, 0});
  d.planes.push_back(PlaneDesc{{0, 0, 5}, {0, 0, -1}, 1});
  World w = World::build(d);
  RenderSettings s;
  s.width = 200;
  s.height = 200;
  s.spp = 64;
  Renderer r(w, s);
  const Camera red(lookAt({0, 0, 0}, {0, 0, -1}, 0.5), s.width, s.height);
  const Camera green(lookAt({0, 0, 0}, {0, 0, 1}, 0.5), s.width, s.height);
  r.start(red);
  // Wait until part of the red frame is on the film.
  for (int i = 0; i < 2000 && r.progress().samplesDone == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_GT(r.progress().samplesDone, 0u);
  ASSERT_FALSE(r.progress().finished);
  const auto gen = r.progress().generation;
  std::thread flusher([&] { r.restart(green); });
  flusher.join();
  EXPECT_EQ(r.progress().generation, gen + 1);
  // Snapshots taken while the new frame renders never show red.
  for (int i = 0; i < 5; ++i) {
    for (const auto& p : r.snapshot().pixels) ASSERT_EQ(p.x, 0.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.wait();
  EXPECT_TRUE(r.progress().finished);
  for (const auto& p : r.snapshot().pixels) {
    ASSERT_EQ(p.x, 0.0);
    ASSERT_NEAR(p.y, 1.0, 1e-12);
  }
}

TEST(Renderer, FlushIsFast) {
  World w = World::build(busyScene());
  RenderSettings s;
  s.width = 256;
  s.height = 256;
  s.spp = 256;
  Renderer r(w, s);
  const Camera cam(kBusyCam, s.width, s.height);
  r.start(cam);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto t0 = std::chrono::steady_clock::now();
  r.stop();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // Generous bound for a loaded 2-core CI machine; typically well under a millisecond.
  EXPECT_LT(ms, 200.0);
  EXPECT_FALSE(r.progress().finished);
}

TEST(Renderer, PartialImagesAreNormalizedByFinishedWeight) {
  // A uniformly emissive view: every pixel that has any sample must already be the exact colour,
  // never darker, at any moment of the render.
  SceneDesc d;
  d.materials.push_back(emissive({0.5, 0.5, 0.5}));
  d.planes.push_back(PlaneDesc{{0, 0, -5}, {0, 0, 1}, 0});
  World w = World::build(d);
  RenderSettings s;
  s.width = 160;
  s.height = 160;
  s.spp = 64;
  Renderer r(w, s);
  r.start(Camera(lookAt({0, 0, 0}, {0, 0, -1}, 0.5), s.width, s.height));
  int checks = 0;
  while (!r.progress().finished && checks < 200) {
    // Weights first: a pixel with weight then has at least that weight in the later snapshot.
    const Image wts = r.film().weights();
    const Image img = r.snapshot();
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
      if (wts.pixels[i].x > 0) {
        ASSERT_NEAR(img.pixels[i].x, 0.5, 1e-12);
      }
    ++checks;
  }
  r.wait();
  EXPECT_GT(checks, 0);
}

TEST(Renderer, FirstPassCoversEveryPixel) {
  World w = World::build(busyScene());
  RenderSettings s;
  s.width = 64;
  s.height = 64;
  s.spp = 16;
  Renderer r(w, s);
  r.start(Camera(kBusyCam, s.width, s.height));
  while (r.progress().passesDone < 1) std::this_thread::sleep_for(std::chrono::microseconds(200));
  const Image wts = r.film().weights();
  for (const auto& p : wts.pixels) ASSERT_GT(p.x, 0.0);
  r.wait();
  EXPECT_EQ(r.progress().passesDone, r.progress().passesTotal);
  EXPECT_EQ(r.progress().samplesDone, r.progress().samplesTotal);
}

TEST(Renderer, LitPlaneFortyKilometresAwayHasNoSpeckles) {
  // Stippling: a fixed epsilon fails far from the origin. Plane y = 40000 (40 km),
  // light 0.25 above it, camera 3 units above: every pixel must be lit, and smoothly.
  SceneDesc d;
  d.materials.push_back(diffuseOnly({1, 1, 1}));
  const double h = 40000;
  d.planes.push_back(PlaneDesc{{0, h, 0}, {0, 1, 0}, 0});
  d.lights.push_back(pointLight({1000.25, h + 0.25, -2000}, {1, 1, 1}));
  // A triangle floor there too: the grid path must be as clean as the plane path.
  SceneDesc tri = d;
  tri.planes.clear();
  addQuad(tri, {900, h, -1900}, {1100, h, -1900}, {1100, h, -2100}, {900, h, -2100}, 0);
  for (const SceneDesc* scene : {&d, &tri}) {
    World w = World::build(*scene);
    RenderSettings s;
    s.width = s.height = 64;
    s.spp = 1;
    const Image img = renderImage(w, lookAt({1000, h + 3, -1995}, {1000.25, h, -2000}, 0.4), s);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const double v = img.at(x, y).x;
        ASSERT_GT(v, 0.0) << "dark speckle at " << x << "," << y;
        if (x > 0) {
          ASSERT_LT(std::abs(v - img.at(x - 1, y).x), 0.2) << "discontinuity at " << x << "," << y;
        }
      }
  }
}

TEST(Renderer, MirrorSphereReflectionsNeverHitTheirOwnSurfaceAtAnyScale) {
  // A mirror sphere at 1e-3, 1 and 1e5 units: self-hits would show as black
  // (the reflection ray would see the mirror itself instead of the bright emissive sky).
  for (double scale : {1e-3, 1.0, 1e5}) {
    SceneDesc d;
    d.materials.push_back(mirror({1, 1, 1}));
    d.materials.push_back(emissive({1, 1, 1}));
    const Vec3 c{scale * 3, scale * 2, -scale * 4};
    d.spheres.push_back(SphereDesc{c, scale, 0});
    d.spheres.push_back(SphereDesc{c, scale * 100, 1});  // an emissive sky around everything
    World w = World::build(d);
    RenderSettings s;
    s.width = s.height = 32;
    s.spp = 1;
    s.maxDepth = 1;
    const Image img = renderImage(w, lookAt(c + Vec3(0, 0, 4 * scale), c, 0.3), s);
    int mirrored = 0;
    for (const auto& p : img.pixels) {
      // Every pixel sees either the sky directly or its reflection in the mirror (depth 1).
      ASSERT_NEAR(p.x, 1.0, 1e-9) << "scale " << scale;
      ++mirrored;
    }
    EXPECT_EQ(mirrored, 32 * 32);
  }
}

}  // namespace

namespace {

TEST(Renderer, PauseHoldsTheWorkersAndResumeFinishesTheSameImage) {
  World w = World::build(busyScene());
  RenderSettings s;
  s.width = 96;
  s.height = 96;
  s.spp = 16;
  s.seed = 5;
  const Camera cam(kBusyCam, s.width, s.height);
  const Image reference = renderImage(w, kBusyCam, s);

  Renderer r(w, s);
  r.start(cam);
  while (r.progress().samplesDone == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
  r.pause();
  // Tiles already in flight finish; wait until the count has settled (bounded for slow machines).
  auto held = r.progress().samplesDone;
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto now = r.progress().samplesDone;
    if (now == held) break;
    held = now;
  }
  const auto rays = r.progress().raysTraced;
  EXPECT_GT(rays, 0u);  // counted live, before the frame ends
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(r.progress().samplesDone, held);
  EXPECT_FALSE(r.progress().finished);
  r.resume();
  r.wait();
  ASSERT_TRUE(r.progress().finished);
  const Image img = r.snapshot();
  for (std::size_t i = 0; i < img.pixels.size(); ++i) ASSERT_EQ(img.pixels[i], reference.pixels[i]);
}

TEST(Renderer, StopEndsAPause) {
  World w = World::build(busyScene());
  RenderSettings s;
  s.width = s.height = 128;
  s.spp = 64;
  Renderer r(w, s);
  r.start(Camera(kBusyCam, s.width, s.height));
  r.pause();
  r.stop();  // must not hang on paused workers
  EXPECT_FALSE(r.paused());
}

}  // namespace
