// The camera formula for non-square images, the depth limit of ray trees, and
// antialiasing: jittered Gaussian-weighted samples soften edges that one centre sample leaves hard.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "raygrid/math/sampling.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/gaussian_filter.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

TEST(Camera, PixelCentreRayFollowsTheStatedFormula) {
  CameraDesc d;
  d.eye = {1, 2, 3};
  d.dir = {0.3, -0.2, -1};
  d.up = {0.1, 1, 0};
  d.halfAngle = 0.4;
  const int w = 40, h = 25;
  const Camera cam(d, w, h);
  const Vec3 D = normalize(d.dir);
  const Vec3 R = normalize(cross(D, d.up));
  const Vec3 U = cross(R, D);
  for (int y : {0, 7, 24})
    for (int x : {0, 13, 39}) {
      const Vec3 expect = normalize(D + (2 * (x + 0.5) / w - 1) * std::tan(0.4) * (double(w) / h) * R +
                                    (1 - 2 * (y + 0.5) / h) * std::tan(0.4) * U);
      const Ray r = cam.pixelCentreRay(x, y);
      EXPECT_EQ(r.origin, d.eye);
      EXPECT_NEAR(r.dir.x, expect.x, 1e-15);
      EXPECT_NEAR(r.dir.y, expect.y, 1e-15);
      EXPECT_NEAR(r.dir.z, expect.z, 1e-15);
    }
  // x runs right, y runs down.
  EXPECT_GT(dot(cam.pixelCentreRay(39, 12).dir, R), 0);
  EXPECT_GT(dot(cam.pixelCentreRay(20, 0).dir, U), 0);
}

TEST(Camera, RaysOfABlockAreEachRayBitForBit) {
  // Camera::rays (AVX-512 lanes where the processor has them) against Camera::ray, for cameras
  // in several directions and places, full and partial blocks, points inside and far outside the
  // image.
  std::uint64_t state = 99;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  };
  for (int round = 0; round < 200; ++round) {
    const Vec3 eye{next() * 2e4 - 1e4, next() * 10, next() * 40 - 20};
    const Vec3 target = eye + Vec3{next() - 0.5, next() - 0.5, next() - 0.5};
    const Camera camera(lookAt(eye, target, 0.05 + next()), 1 + round * 7, 1 + round * 3);
    double fx[16], fy[16];
    const int count = 1 + round % 16;
    for (int k = 0; k < count; ++k) {
      fx[k] = round % 5 == 0 ? next() * 1e7 - 5e6 : std::floor(next() * 2000) + 0.5;
      fy[k] = round % 5 == 0 ? next() * 1e7 - 5e6 : std::floor(next() * 2000) + 0.5;
    }
    Ray rays[16];
    camera.rays(fx, fy, count, rays);
    for (int k = 0; k < count; ++k) {
      const Ray one = camera.ray(fx[k], fy[k]);
      EXPECT_EQ(std::memcmp(&one, &rays[k], sizeof one), 0) << "round " << round << " lane " << k;
    }
  }
}

TEST(Camera, NffAngleSpansThePixelCentres) {
  CameraDesc d;
  d.halfAngle = 0.5;
  d.angleSpansPixelCentres = true;
  const Camera cam(d, 9, 9);
  // The first and last rows' centres sit exactly at ±halfAngle.
  const double top = std::atan2(cam.pixelCentreRay(4, 0).dir.y, -cam.pixelCentreRay(4, 0).dir.z);
  const double bottom = std::atan2(cam.pixelCentreRay(4, 8).dir.y, -cam.pixelCentreRay(4, 8).dir.z);
  EXPECT_NEAR(top, 0.5, 1e-12);
  EXPECT_NEAR(bottom, -0.5, 1e-12);
}

TEST(RayTree, MaxDepthBoundsTheReflectionsBetweenTwoMirrors) {
  // Two facing mirrors: every reflection hits the other mirror, so depth alone ends the tree.
  SceneDesc d;
  d.materials.push_back(mirror({0.9, 0.9, 0.9}));
  d.planes.push_back(PlaneDesc{{0, 0, -1}, {0, 0, 1}, 0});
  d.planes.push_back(PlaneDesc{{0, 0, 1}, {0, 0, -1}, 0});
  World w = World::build(d);
  for (int depth : {0, 1, 5}) {
    RenderSettings s;
    s.width = s.height = 2;
    s.spp = 1;
    s.maxDepth = depth;
    Renderer r(w, s);
    r.render(Camera(lookAt({0, 0, 0}, {0, 0, -1}, 0.3), 2, 2));
    EXPECT_EQ(r.stats().rays[int(RayKind::Reflection)], std::uint64_t(4 * depth)) << depth;
  }
}

TEST(RayTree, WeightCutOffEndsDimTrees) {
  // Mirrors of reflectance 0.1: after 4 bounces the weight is 1e-4, the cut-off.
  SceneDesc d;
  d.materials.push_back(mirror({0.1, 0.1, 0.1}));
  d.planes.push_back(PlaneDesc{{0, 0, -1}, {0, 0, 1}, 0});
  d.planes.push_back(PlaneDesc{{0, 0, 1}, {0, 0, -1}, 0});
  World w = World::build(d);
  RenderSettings s;
  s.width = s.height = 1;
  s.spp = 1;
  s.maxDepth = 50;
  Renderer r(w, s);
  r.render(Camera(lookAt({0, 0, 0}, {0, 0, -1}, 0.3), 1, 1));
  EXPECT_LE(r.stats().rays[int(RayKind::Reflection)], 4u);
  EXPECT_GE(r.stats().rays[int(RayKind::Reflection)], 3u);
}

TEST(Antialiasing, JitteredSamplesSoftenAnEdgeThatOneSampleLeavesHard) {
  // An emissive half-plane whose edge crosses the image at a slant.
  SceneDesc d;
  d.materials.push_back(emissive({1, 1, 1}));
  addQuad(d, {-100, -100, 0}, {0.13, -100, 0}, {0.37, 100, 0}, {-100, 100, 0}, 0);
  World w = World::build(d);
  const CameraDesc cam = lookAt({0, 0, 10}, {0, 0, 0}, 0.1);
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 1;
  int intermediate1 = 0;
  for (const auto& p : renderImage(w, cam, s).pixels) intermediate1 += p.x > 0.01 && p.x < 0.99;
  EXPECT_EQ(intermediate1, 0);
  s.spp = 16;
  const Image aa = renderImage(w, cam, s);
  int intermediate16 = 0;
  for (const auto& p : aa.pixels) {
    intermediate16 += p.x > 0.01 && p.x < 0.99;
    ASSERT_GE(p.x, 0.0);
    ASSERT_LE(p.x, 1.0 + 1e-12);  // normalized weights: never brighter than the surface
  }
  EXPECT_GE(intermediate16, 32);  // at least one softened pixel per row
}

TEST(Antialiasing, GaussianWeightFallsWithDistanceAndStrataCoverThePixel) {
  const GaussianFilter f{1.0, 0.5};
  EXPECT_DOUBLE_EQ(f.weight({0, 0}), 1.0);
  EXPECT_NEAR(f.weight({0.5, 0}), std::exp(-0.5), 1e-15);
  EXPECT_LT(f.weight({1, 1}), f.weight({0.5, 0.5}));
  // 16 stratified samples in a per-pixel order land one in each cell of a 4x4 grid.
  bool seen[16] = {};
  for (std::uint32_t i = 0; i < 16; ++i) {
    const Vec2 u = stratified2D(permuteIndex(i, 16, 12345), 16, 0.5, 0.5);
    const int cell = int(u.x * 4) + 4 * int(u.y * 4);
    EXPECT_FALSE(seen[cell]);
    seen[cell] = true;
  }
}
