// Lights sampled in lanes (render/light_lanes.h): every lane's shadow ray, its length and what it
// carries are the scalar viewLight, sampleLight, litSample and offsetRayOrigin's, bit for bit, and
// images rendered with the lanes are the bytes of those rendered without.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <random>

#include "raygrid/geometry/ray_offset.h"
#include "raygrid/math/random.h"
#include "raygrid/render/light_lanes.h"
#include "raygrid/render/light_sample.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Vec3 unitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return normalize(Vec3{g(rng), g(rng), g(rng)});
}

// A light of every kind the lanes take, with and without radius and falloff.
LightDesc randomLight(std::mt19937_64& rng, int kind) {
  std::uniform_real_distribution<double> u(0, 1);
  LightDesc l;
  l.kind = kind == 0 ? LightKind::Directional : kind == 1 ? LightKind::Spot : LightKind::Point;
  l.position = {u(rng) * 8 - 4, u(rng) * 6, u(rng) * 8 - 4};
  l.direction = unitVector(rng);
  l.diffuse = {u(rng), u(rng), u(rng)};
  l.specular = {u(rng), u(rng), u(rng)};
  if (u(rng) < 0.5) {
    l.constantAtten = 0.5 + u(rng);
    l.linearAtten = u(rng) * 0.3;
    l.quadraticAtten = u(rng) * 0.1;
  }
  l.spotCutoff = 0.2 + u(rng);
  l.spotDropoff = double(int(u(rng) * 40));  // 0 (none) to 39
  return l;
}

}  // namespace

TEST(LightLanes, EveryLaneIsTheScalarSample) {
  if (!lightLanesAvailable()) GTEST_SKIP() << "no AVX-512 here: lights are sampled one by one";
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int lit = 0, unlit = 0, checked = 0;
  for (int round = 0; round < 3000; ++round) {
    const LightDesc desc = randomLight(rng, round % 3);
    // Radius 0 (a point), one the points can lie inside, or a small sphere.
    const double radius = desc.kind == LightKind::Directional ? 0 : (round / 3) % 3 == 0 ? 0 : u(rng) * 2.5;
    const PreparedLight light = PreparedLight::make(desc, radius);
    HitLanes hits;
    hits.count = 1 + int(u(rng) * HitLanes::kWidth) % HitLanes::kWidth;
    hits.shadowRays = round % 4 == 0 ? 3 : 1;
    PhongPoint phong[HitLanes::kWidth];
    Vec3 p[HitLanes::kWidth], ng[HitLanes::kWidth];
    double offsetScale[HitLanes::kWidth];
    LightLaneSamples samples;
    // Either group of the sixteen lanes.
    const int group = round % 2, first = group * HitLanes::kWidth;
    for (int k = 0; k < HitLanes::kWidth; ++k) {
      // Points near and far from the light, one of them at its centre now and then.
      p[k] = round % 97 == 0 && k == 0 ? desc.position : Vec3{u(rng) * 10 - 5, u(rng) * 4 - 1, u(rng) * 10 - 5};
      ng[k] = unitVector(rng);
      offsetScale[k] = u(rng) * 6;
      PhongPoint& s = phong[k];
      s.n = u(rng) < 0.8 ? ng[k] : unitVector(rng);
      s.v = unitVector(rng);
      s.diffuse = {u(rng), u(rng), u(rng)};
      s.specular = u(rng) < 0.3 ? Color(0.0) : Color{u(rng), u(rng), u(rng)};
      s.specularOn = maxComponent(s.specular) > 0;
      const double shininess[] = {0, 1, 2, 30, 300, 4096, 1 << 20};
      s.shininess = shininess[int(u(rng) * 7) % 7];
      s.weight = u(rng) < 0.05 ? Color(0.0) : Color{u(rng), u(rng), u(rng)};
      for (int a = 0; a < 3; ++a) {
        hits.p[a][k] = p[k][a];
        hits.ng[a][k] = ng[k][a];
        hits.n[a][k] = s.n[a];
        hits.v[a][k] = s.v[a];
        hits.diffuse[a][k] = s.diffuse[a];
        hits.specular[a][k] = s.specular[a];
        hits.weight[a][k] = s.weight[a];
      }
      hits.offset[k] = rayOffsetMagnitude(p[k], offsetScale[k]);
      hits.shininess[k] = std::int64_t(s.shininess);
      if (s.specularOn) hits.specularOn |= 1u << k;
      // Uniform numbers over [0, 1), the quarter turns of the angle's series and its ends included.
      const double ends[] = {0.0, 0.25, 0.5, 0.75, 0.125, 0.999999999};
      samples.u[0][first + k] = u(rng);
      samples.u[1][first + k] = round % 11 == 0 ? ends[k % 6] : u(rng);
    }
    // Every lane of the group's rays is written, traced or not: a sentinel's bits never remain.
    const double sentinel = std::bit_cast<double>(std::uint64_t(0x7ff4dead0000beefull));
    for (int k = first; k < first + HitLanes::kWidth; ++k) {
      for (int a = 0; a < 3; ++a) samples.ray.o[a][k] = samples.ray.d[a][k] = samples.carried[a][k] = sentinel;
      samples.ray.tmax[k] = sentinel;
    }
    const unsigned mask = sampleLightLanes(light.lanes(), hits, samples, group);
    for (int k = first; k < first + HitLanes::kWidth; ++k) {
      for (int a = 0; a < 3; ++a) {
        ASSERT_FALSE(sameBits(sentinel, samples.ray.o[a][k])) << "round " << round << " lane " << k;
        ASSERT_FALSE(sameBits(sentinel, samples.ray.d[a][k])) << "round " << round << " lane " << k;
        ASSERT_FALSE(sameBits(sentinel, samples.carried[a][k])) << "round " << round << " lane " << k;
      }
      ASSERT_FALSE(sameBits(sentinel, samples.ray.tmax[k])) << "round " << round << " lane " << k;
      // The direction's signs, where a ray is traced (a packet's octant).
      if (mask >> (k - first) & 1) {
        for (int a = 0; a < 3; ++a) {
          ASSERT_EQ(bool(samples.negative[group][a] >> (k - first) & 1), samples.ray.d[a][k] < 0)
              << "round " << round << " lane " << k;
        }
      }
    }
    for (int k = 0; k < HitLanes::kWidth; ++k) {
      const int lane = first + k;
      bool expected = false;
      LightSample ls;
      Color carried;
      const LightView view = viewLight(light, p[k]);
      if (k < hits.count && view.valid && !view.below(phong[k].n)) {
        ls = sampleLight(light, view, {samples.u[0][lane], samples.u[1][lane]});
        expected = litSample(ls, phong[k], hits.shadowRays, 1.0, carried);
      }
      ASSERT_EQ(expected, bool(mask >> k & 1)) << "round " << round << " lane " << k;
      ++checked;
      if (!expected) {
        ++unlit;
        continue;
      }
      ++lit;
      const Vec3 origin = offsetRayOrigin(p[k], ng[k], ls.dir, offsetScale[k]);
      for (int a = 0; a < 3; ++a) {
        ASSERT_TRUE(sameBits(ls.dir[a], samples.ray.d[a][lane])) << "round " << round << " lane " << k;
        ASSERT_TRUE(sameBits(origin[a], samples.ray.o[a][lane])) << "round " << round << " lane " << k;
        ASSERT_TRUE(sameBits(carried[a], samples.carried[a][lane])) << "round " << round << " lane " << k;
      }
      ASSERT_TRUE(sameBits(ls.distance, samples.ray.tmax[lane])) << "round " << round << " lane " << k;
    }
  }
  // Both answers were seen often, so the comparison covered lit and unlit lanes.
  EXPECT_GT(lit, checked / 10);
  EXPECT_GT(unlit, checked / 10);
}

TEST(LightLanes, UniformNumbersAreTheStreamsBits) {
  if (!lightLanesAvailable()) GTEST_SKIP() << "no AVX-512 here: lights are sampled one by one";
  std::mt19937_64 rng(11);
  for (int round = 0; round < 2000; ++round) {
    std::uint64_t keys[HitLanes::kWidth];
    for (auto& k : keys) k = round == 0 ? 0 : round == 1 ? ~0ull : rng();
    const std::uint32_t dimension = round % 3 == 0 ? std::uint32_t(rng()) : std::uint32_t(round % 64);
    double out[HitLanes::kWidth];
    uniformLanes(keys, dimension, out);
    for (int k = 0; k < HitLanes::kWidth; ++k)
      ASSERT_TRUE(sameBits(out[k], RandomStream{keys[k]}.uniform(dimension))) << "round " << round << " lane " << k;
  }
}

namespace {

// Lights of every kind over a floor, spheres and a box; a material whose shininess is not an
// integer (its hits sample the lights one by one, between hits that take the lanes).
SceneDesc lightsOfEveryKind(int extraLights) {
  SceneDesc d;
  d.ambient = {0.05, 0.05, 0.05};
  d.background = {0.1, 0.1, 0.15};
  d.materials.push_back(diffuseOnly({0.6, 0.6, 0.5}));
  MaterialDesc shiny = mirror({0.3, 0.3, 0.3});
  shiny.diffuse = {0.5, 0.2, 0.2};
  shiny.shininess = 60;
  d.materials.push_back(shiny);
  MaterialDesc fractional = diffuseOnly({0.2, 0.5, 0.3});
  fractional.specular = {0.4, 0.4, 0.4};
  fractional.shininess = 12.5;
  d.materials.push_back(fractional);
  d.planes.push_back(PlaneDesc{{0, 0, 0}, {0, 1, 0}, 0});
  addSphere(d, {-1, 0.8, 0}, 0.8, 1);
  addSphere(d, {1.2, 0.6, -0.5}, 0.6, 2);
  addBox(d, {-0.3, 0, 1}, {0.4, 0.7, 1.6}, 0);
  LightDesc sphere = pointLight({1, 4, 2}, {0.5, 0.5, 0.45}, 1, 0.05, 0.01);
  sphere.radius = 0.5;
  d.lights.push_back(sphere);
  LightDesc spot = pointLight({-1, 5, 1}, {0.4, 0.4, 0.5});
  spot.kind = LightKind::Spot;
  spot.direction = normalize(Vec3{0.1, -1, -0.2});
  spot.spotCutoff = 0.5;
  spot.spotDropoff = 3;
  spot.radius = 0.3;
  d.lights.push_back(spot);
  LightDesc sun;
  sun.kind = LightKind::Directional;
  sun.direction = normalize(Vec3{0.3, -1, -0.4});
  sun.diffuse = sun.specular = {0.15, 0.15, 0.12};
  d.lights.push_back(sun);
  d.lights.push_back(pointLight({-3, 2, 3}, {0.2, 0.25, 0.3}));
  for (int i = 0; i < extraLights; ++i) {
    LightDesc l = pointLight({-4.0 + i, 3.0 + 0.1 * i, -2.0 + 0.5 * i}, {0.05, 0.04, 0.03});
    l.radius = 0.1 * (i % 3);
    d.lights.push_back(l);
  }
  return d;
}

const CameraDesc kCam = lookAt({0.5, 2.2, 6}, {0, 0.5, 0}, 0.55);

void expectSameWithAndWithoutLanes(const SceneDesc& desc, RenderSettings s) {
  if (!lightLanesAvailable()) GTEST_SKIP() << "no AVX-512 here: lights are sampled one by one";
  const World world = World::build(desc);
  s.width = 45;
  s.height = 29;
  s.packets = true;
  s.lightLanes = true;
  const Image lanes = renderImage(world, kCam, s);
  s.lightLanes = false;
  EXPECT_TRUE(sameBytes(lanes, renderImage(world, kCam, s)));
  s.packets = false;
  EXPECT_TRUE(sameBytes(lanes, renderImage(world, kCam, s)));
}

}  // namespace

TEST(LightLanes, LightsOfEveryKindGiveTheSameBytes) {
  RenderSettings s;
  s.spp = 2;
  expectSameWithAndWithoutLanes(lightsOfEveryKind(0), s);
}

TEST(LightLanes, ManyLightsAndSeveralRaysEachGiveTheSameBytes) {
  RenderSettings s;
  s.spp = 1;
  s.shadowRaysPerLight = 3;
  s.threads = 2;
  expectSameWithAndWithoutLanes(lightsOfEveryKind(9), s);
}
