// World's shadow answers against the walk they replace: every hit nearest first from origins
// offset past each transmissive surface, over the whole scene. Glass spheres, glass triangles,
// more transmissive primitives than are tested one by one, transmissive planes, an opaque object
// inside a glass sphere, a scene of glass alone; single rays, 8- and 16-ray packets.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "../render/scene_builders.h"
#include "raygrid/accel/world.h"
#include "raygrid/geometry/ray_offset.h"
#include "raygrid/geometry/shape_lanes.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

constexpr int kOpaque = 0, kGlass = 1;

struct Uniform {
  std::mt19937_64 engine;
  explicit Uniform(unsigned seed) : engine(seed) {}
  double uniform() { return std::uniform_real_distribution<double>(0, 1)(engine); }
  double in(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  Vec3 point(double half) { return {in(-half, half), in(-half, half), in(-half, half)}; }
};

SceneDesc withMaterials() {
  SceneDesc s;
  s.materials.push_back(diffuseOnly({0.7, 0.7, 0.7}));
  MaterialDesc glass;
  glass.transmission = {0.8, 0.9, 0.7};
  glass.ior = 1.5;
  s.materials.push_back(glass);
  return s;
}

void addOpaqueClutter(SceneDesc& s, Uniform& rng, int spheres, int triangles) {
  for (int i = 0; i < spheres; ++i) addSphere(s, rng.point(4), rng.in(0.15, 0.5), kOpaque);
  for (int i = 0; i < triangles; ++i) {
    TriangleDesc t;
    const Vec3 c = rng.point(4);
    for (auto& v : t.v) v.position = c + rng.point(0.5);
    t.material = kOpaque;
    s.triangles.push_back(t);
  }
}

// Three glass spheres (tested one by one) among opaque spheres and triangles, on an opaque floor.
SceneDesc glassSpheres() {
  SceneDesc s = withMaterials();
  Uniform rng(21);
  addSphere(s, {-1.5, 0, 0}, 1.2, kGlass);
  addSphere(s, {1.8, 0.5, -0.5}, 0.9, kGlass);
  addSphere(s, {0, 2, 1.5}, 0.7, kGlass);
  addOpaqueClutter(s, rng, 25, 80);
  s.planes.push_back(PlaneDesc{{0, -4.5, 0}, {0, 1, 0}, kOpaque});
  return s;
}

// Two glass boxes: 24 transmissive triangles, more than are tested one by one.
SceneDesc glassTriangles() {
  SceneDesc s = withMaterials();
  Uniform rng(22);
  addBox(s, {-2.5, -1, -1}, {-0.5, 1.5, 1.2}, kGlass);
  addBox(s, {0.5, -2, -2}, {2.5, 0, 2}, kGlass);
  addOpaqueClutter(s, rng, 20, 60);
  return s;
}

// A single glass box: 12 transmissive triangles, and the few-primitives case with triangles
// alone: two glass quads (4 triangles) and one glass sphere.
SceneDesc fewGlassTriangles() {
  SceneDesc s = withMaterials();
  Uniform rng(23);
  addQuad(s, {-3, -3, 0.5}, {3, -3, 0.5}, {3, 3, 0.5}, {-3, 3, 0.5}, kGlass);
  addQuad(s, {-1, -3, -3}, {-1, 3, -3}, {-1, 3, 3}, {-1, -3, 3}, kGlass);
  addSphere(s, {2, 2, -2}, 0.8, kGlass);
  addOpaqueClutter(s, rng, 20, 60);
  return s;
}

// Forty glass spheres and thirty glass triangles mixed with opaque ones: the transmissive grid.
SceneDesc manyGlass() {
  SceneDesc s = withMaterials();
  Uniform rng(24);
  for (int i = 0; i < 40; ++i) addSphere(s, rng.point(4), rng.in(0.2, 0.6), kGlass);
  for (int i = 0; i < 30; ++i) {
    TriangleDesc t;
    const Vec3 c = rng.point(4);
    for (auto& v : t.v) v.position = c + rng.point(0.8);
    t.material = kGlass;
    s.triangles.push_back(t);
  }
  addOpaqueClutter(s, rng, 30, 90);
  s.planes.push_back(PlaneDesc{{0, 0, -4.8}, {0, 0, 1}, kGlass});
  s.planes.push_back(PlaneDesc{{0, -4.7, 0}, {0, 1, 0}, kOpaque});
  return s;
}

// An opaque sphere and an opaque box inside a large glass sphere, nothing else opaque.
SceneDesc opaqueInsideGlass() {
  SceneDesc s = withMaterials();
  addSphere(s, {0, 0, 0}, 3, kGlass);
  addSphere(s, {0.8, 0.3, 0}, 0.9, kOpaque);
  addBox(s, {-1.8, -0.6, -0.6}, {-0.6, 0.6, 0.6}, kOpaque);
  addSphere(s, {0, -1.6, 1.2}, 0.5, kGlass);  // glass inside the glass too
  return s;
}

// Glass only: spheres, a box and a plane, nothing that blocks.
SceneDesc glassOnly() {
  SceneDesc s = withMaterials();
  Uniform rng(25);
  for (int i = 0; i < 5; ++i) addSphere(s, rng.point(3), rng.in(0.3, 0.9), kGlass);
  addBox(s, {-1, -1, -1}, {0.5, 0.4, 0.7}, kGlass);
  s.planes.push_back(PlaneDesc{{0, -4, 0}, {0, 1, 0}, kGlass});
  return s;
}

// What a shadow ray does: whether the light is reached, and the transmissive hits crossed on the
// way (every field, bit for bit), each from the origin offset past the one before.
struct ShadowPath {
  bool reached = false;
  std::vector<Hit> crossed;
};

bool sameHit(const Hit& a, const Hit& b) {
  return std::bit_cast<std::uint64_t>(a.t) == std::bit_cast<std::uint64_t>(b.t) && a.prim == b.prim &&
         std::bit_cast<std::uint64_t>(a.u) == std::bit_cast<std::uint64_t>(b.u) &&
         std::bit_cast<std::uint64_t>(a.v) == std::bit_cast<std::uint64_t>(b.v);
}

bool samePath(const ShadowPath& a, const ShadowPath& b) {
  if (a.reached != b.reached) return false;
  if (!a.reached) return true;  // dark: what was crossed before does not matter
  if (a.crossed.size() != b.crossed.size()) return false;
  for (std::size_t i = 0; i < a.crossed.size(); ++i)
    if (!sameHit(a.crossed[i], b.crossed[i])) return false;
  return true;
}

// The attenuating walk of Shader::traceShadow with `next` as its nearest-hit query.
using NearestQuery = std::function<std::optional<Hit>(const Ray&, double)>;
ShadowPath walk(const World& w, Ray ray, double tmax, const NearestQuery& next) {
  ShadowPath path;
  const Vec3 target = std::isfinite(tmax) ? ray.at(tmax) : Vec3{};
  for (int i = 0; i < 64; ++i) {
    const std::optional<Hit> hit = next(ray, tmax);
    if (!hit) {
      path.reached = true;
      return path;
    }
    const SurfacePoint sp = w.surface(ray, *hit, World::SurfaceUv::WhenTextured);
    if (!w.materials()[std::size_t(sp.material)].hasTransmission()) return path;
    path.crossed.push_back(*hit);
    ray.origin = offsetRayOrigin(sp.p, sp.ng, ray.dir, sp.offsetScale);
    if (std::isfinite(tmax)) tmax = dot(target - ray.origin, ray.dir);
  }
  return path;
}

// The reference: every hit of the scene, nearest first.
ShadowPath nearestFirst(const World& w, const Ray& r, double tmax) {
  return walk(w, r, tmax, [&](const Ray& ray, double t) { return w.intersect(ray, t); });
}

// The any-hit answer, then the transmissive primitives alone where it says Transmissive.
ShadowPath anyHitFirst(const World& w, const Ray& r, double tmax, ShadowOcclusion o) {
  if (o == ShadowOcclusion::Clear) return {true, {}};
  if (o == ShadowOcclusion::Opaque) return {};
  return walk(w, r, tmax, [&](const Ray& ray, double t) { return w.intersectTransmissive(ray, t); });
}

struct Counts {
  int clear = 0, opaque = 0, throughGlass = 0, blockedBehindGlass = 0;
};

// Shadow rays from points in the scene toward points (lights), a fifth of them toward infinity.
void compareWithNearestFirst(const SceneDesc& desc, unsigned seed, Counts& c) {
  const World w = World::build(desc);
  Uniform rng(seed);
  for (int i = 0; i < 20000; ++i) {
    const Vec3 o = rng.point(5);
    const bool infinite = i % 5 == 0;
    const Vec3 d = normalize(infinite ? rng.point(1) : rng.point(6) - o);
    const double tmax = infinite ? kInfinity : rng.in(0.5, 9);
    const Ray r{o, d};
    const ShadowPath reference = nearestFirst(w, r, tmax);
    const ShadowOcclusion o1 = w.shadowOcclusion(r, tmax);
    const ShadowPath anyHit = anyHitFirst(w, r, tmax, o1);
    ASSERT_TRUE(samePath(reference, anyHit))
        << "ray " << i << ": reached " << reference.reached << " / " << anyHit.reached << ", crossed "
        << reference.crossed.size() << " / " << anyHit.crossed.size();
    // The class says exactly what the reference met first.
    if (reference.reached && reference.crossed.empty()) {
      EXPECT_EQ(int(o1), int(ShadowOcclusion::Clear)) << "ray " << i;
      ++c.clear;
    } else if (reference.reached) {
      EXPECT_EQ(int(o1), int(ShadowOcclusion::Transmissive)) << "ray " << i;
      ++c.throughGlass;
    } else {
      EXPECT_EQ(int(o1), int(ShadowOcclusion::Opaque)) << "ray " << i;
      ++(reference.crossed.empty() ? c.opaque : c.blockedBehindGlass);
    }
  }
}

// compareWithNearestFirst, and at least atLeast's rays of each kind.
Counts expectSameAsNearestFirst(const SceneDesc& desc, unsigned seed, const Counts& atLeast) {
  Counts c;
  compareWithNearestFirst(desc, seed, c);
  EXPECT_GE(c.clear, atLeast.clear);
  EXPECT_GE(c.opaque, atLeast.opaque);
  EXPECT_GE(c.throughGlass, atLeast.throughGlass);
  EXPECT_GE(c.blockedBehindGlass, atLeast.blockedBehindGlass);
  return c;
}

}  // namespace

// Each scene with the fewest rays of each kind it must give (0: not asked), so that every
// branch of the answer is checked on it.
TEST(WorldShadow, GlassSpheresAsNearestFirst) { expectSameAsNearestFirst(glassSpheres(), 1, {1000, 1000, 500, 100}); }

TEST(WorldShadow, GlassTrianglesThroughTheirGridAsNearestFirst) {
  expectSameAsNearestFirst(glassTriangles(), 2, {1000, 0, 500, 100});
}

TEST(WorldShadow, FewGlassTrianglesTestedDirectlyAsNearestFirst) {
  expectSameAsNearestFirst(fewGlassTriangles(), 3, {0, 0, 500, 100});
}

TEST(WorldShadow, ManyGlassPrimitivesAndPlanesAsNearestFirst) {
  expectSameAsNearestFirst(manyGlass(), 4, {200, 0, 1000, 1000});
}

// Rays from inside the glass straight onto the inner object (opaque), and rays that cross the
// outer glass before they meet it (blocked behind glass).
TEST(WorldShadow, OpaqueObjectInsideGlassAsNearestFirst) {
  expectSameAsNearestFirst(opaqueInsideGlass(), 5, {0, 200, 1000, 300});
}

TEST(WorldShadow, GlassOnlyAsNearestFirst) {
  const World w = World::build(glassOnly());
  EXPECT_EQ(w.opaqueGrid().occupancy().totalRefs, 0u);
  const Counts c = expectSameAsNearestFirst(glassOnly(), 6, {0, 0, 5000, 0});
  EXPECT_EQ(c.opaque + c.blockedBehindGlass, 0);
}

TEST(WorldShadow, OpaqueGridOnlyWhereSomethingTransmits) {
  SceneDesc s = glassSpheres();
  const World glass = World::build(s);
  EXPECT_GT(glass.opaqueGridBytes(), 0u);
  EXPECT_NE(&glass.opaqueGrid(), &glass.grid());
  EXPECT_EQ(glass.opaqueGrid().occupancy().totalRefs > 0, true);
  // Everything the shadow rays keep: the opaque grid and the three glass spheres' copies.
  EXPECT_GE(glass.shadowGridsBytes(), glass.opaqueGridBytes() + 3 * sizeof(Sphere));
  for (auto& sp : s.spheres) sp.material = kOpaque;
  const World opaque = World::build(s);
  EXPECT_EQ(opaque.opaqueGridBytes(), 0u);
  EXPECT_EQ(opaque.shadowGridsBytes(), 0u);
  EXPECT_EQ(&opaque.opaqueGrid(), &opaque.grid());
}

// Past eight glass primitives the transmissive ones get a grid of their own, counted too (it
// holds some 13 KiB here: without it the sum falls below the bound).
TEST(WorldShadow, ShadowGridsBytesCountTheTransmissiveGrid) {
  const World w = World::build(manyGlass());
  const std::size_t copies = 40 * sizeof(Sphere) + 30 * sizeof(Triangle) + 70 * sizeof(std::uint32_t);
  EXPECT_GT(w.shadowGridsBytes(), w.opaqueGridBytes() + copies + 1024);
}

// An opaque surface closer to a glass one than the offset a ray starts past it: the walk from
// the offset origin starts beyond it and misses it; the any-hit walk from the shaded point meets
// it on the segment to the light, which is where it is.
TEST(WorldShadow, OpaqueWithinAnOffsetOfGlassBlocks) {
  SceneDesc s = withMaterials();
  addQuad(s, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, kGlass);
  const double offset = rayOffsetMagnitude({0, 0, 0}, 1);
  const double z = offset / 4;
  addQuad(s, {-1, -1, z}, {1, -1, z}, {1, 1, z}, {-1, 1, z}, kOpaque);
  const World w = World::build(s);
  const Ray r{{0.1, 0.2, -2}, {0, 0, 1}};
  const ShadowPath reference = nearestFirst(w, r, 4);
  ASSERT_TRUE(reference.reached);
  ASSERT_EQ(reference.crossed.size(), 1u);
  EXPECT_EQ(int(w.shadowOcclusion(r, 4)), int(ShadowOcclusion::Opaque));
  // Beyond the offset both agree.
  SceneDesc far = s;
  for (int i = 2; i < 4; ++i)
    for (auto& v : far.triangles[std::size_t(i)].v) v.position.z = 4 * offset;
  const World wf = World::build(far);
  EXPECT_FALSE(nearestFirst(wf, r, 4).reached);
  EXPECT_EQ(int(wf.shadowOcclusion(r, 4)), int(ShadowOcclusion::Opaque));
}

// Packets: 4×2 and 4×4 blocks of points on a floor toward one light point (coherent), and
// scattered rays (answered lane by lane), each lane as the single ray answers, invalid lanes
// left as they were; the same rays in lanes (shadowOcclusionLanes, the opaque walk alone and
// occludedLanes) likewise, whatever the other lanes hold.
TEST(WorldShadow, PacketsAnswerAsSingleRays) {
  struct Case {
    SceneDesc desc;
    bool blocks;
  };
  for (const Case& c : {Case{glassSpheres(), true}, Case{glassTriangles(), true}, Case{manyGlass(), true},
                        Case{opaqueInsideGlass(), true}, Case{glassOnly(), false}}) {
    const World w = World::build(c.desc);
    Uniform rng(9);
    int seen[3] = {};
    for (int p = 0; p < 3000; ++p) {
      const bool wide = p % 2 == 1;
      const int width = wide ? Grid::kWidePacketSize : Grid::kPacketSize;
      Ray rays[Grid::kWidePacketSize];
      double tmax[Grid::kWidePacketSize];
      const Vec3 light = rng.point(5);
      const Vec3 corner = rng.point(4.5);
      const double step = rng.in(0.001, 0.2);
      const bool scattered = p % 7 == 0;
      for (int k = 0; k < width; ++k) {
        const Vec3 o = scattered ? rng.point(5) : corner + Vec3{step * (k % 4), 0, step * (k / 4)};
        const Vec3 target = scattered ? rng.point(5) : light;
        rays[k] = Ray{o, normalize(target - o)};
        tmax[k] = p % 5 == 0 ? kInfinity : length(target - o);
      }
      const unsigned valid = p % 3 == 0 ? unsigned(rng.uniform() * double(1u << width)) : (1u << width) - 1;
      ShadowOcclusion out[Grid::kWidePacketSize];
      std::fill(std::begin(out), std::end(out), ShadowOcclusion(7));
      if (wide)
        w.shadowOcclusion16(rays, tmax, valid, out);
      else
        w.shadowOcclusion8(rays, tmax, valid, out);
      // The same rays in lanes, read in place: the other lanes hold NaNs where a packet of this
      // width reads them, else nothing written.
      RayLanes lanes;
      for (int k = 0; k < width; ++k) {
        const bool in = valid >> k & 1;
        for (int a = 0; a < 3; ++a) {
          lanes.o[a][k] = in ? rays[k].origin[a] : std::nan("");
          lanes.d[a][k] = in ? rays[k].dir[a] : std::nan("");
        }
        lanes.tmax[k] = in ? tmax[k] : std::nan("");
      }
      ShadowOcclusion inLanes[Grid::kWidePacketSize];
      w.shadowOcclusionLanes(lanes, valid, inLanes);
      const unsigned blocked = w.occludedOpaqueLanes(lanes, valid);
      const unsigned occluded = w.occludedLanes(lanes, valid);
      ASSERT_EQ(blocked & ~valid, 0u) << "packet " << p;
      ASSERT_EQ(occluded & ~valid, 0u) << "packet " << p;
      for (int k = 0; k < width; ++k) {
        if (!(valid >> k & 1)) {
          ASSERT_EQ(int(out[k]), 7) << "packet " << p << " lane " << k;
          continue;
        }
        const ShadowOcclusion single = w.shadowOcclusion(rays[k], tmax[k]);
        ASSERT_EQ(int(out[k]), int(single)) << "packet " << p << " lane " << k;
        ASSERT_EQ(int(inLanes[k]), int(single)) << "packet " << p << " lane " << k;
        ASSERT_EQ(bool(blocked >> k & 1), w.occludedOpaque(rays[k], tmax[k])) << "packet " << p << " lane " << k;
        ASSERT_EQ(bool(blocked >> k & 1), single == ShadowOcclusion::Opaque) << "packet " << p << " lane " << k;
        ASSERT_EQ(bool(occluded >> k & 1), w.occluded(rays[k], tmax[k])) << "packet " << p << " lane " << k;
        ++seen[int(single)];
      }
    }
    EXPECT_GT(seen[int(ShadowOcclusion::Clear)], 1000);
    EXPECT_GT(seen[int(ShadowOcclusion::Transmissive)], 1000);
    if (c.blocks) {
      EXPECT_GT(seen[int(ShadowOcclusion::Opaque)], 1000);
    }
  }
}

// The viewer's rebuild at another resolution rebuilds the opaque grid too, with the same answers.
TEST(WorldShadow, RebuiltGridsAnswerAlike) {
  const World fresh = World::build(manyGlass());
  World rebuilt = World::build(manyGlass());
  GridSettings coarse;
  coarse.resolution = GridResolution{5, 4, 3};
  rebuilt.rebuildGrid(coarse);
  EXPECT_EQ(rebuilt.grid().resolution(), coarse.resolution);
  EXPECT_EQ(rebuilt.opaqueGrid().resolution(), coarse.resolution);
  EXPECT_NE(fresh.opaqueGrid().resolution(), coarse.resolution);
  Uniform rng(31);
  int opaque = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3 o = rng.point(5);
    const Ray r{o, normalize(rng.point(1))};
    const double tmax = rng.in(0.5, 9);
    const ShadowOcclusion expected = fresh.shadowOcclusion(r, tmax);
    ASSERT_EQ(int(rebuilt.shadowOcclusion(r, tmax)), int(expected)) << "ray " << i;
    opaque += expected == ShadowOcclusion::Opaque;
  }
  EXPECT_GT(opaque, 500);
}
