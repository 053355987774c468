// The bench's scene and ray preparation: primary rays are the renderer's camera rays, float
// geometry and the other rays really are float (bit for bit, checked without a float conversion
// the compiler could fold), packets are pixel blocks, triangle corners are relabelled without
// changing the triangle, and disagreements are judged against the brute force.
#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <vector>

#include "raygrid/accel/world.h"
#include "raygrid/cli/bench_rays.h"
#include "raygrid/render/camera.h"

namespace raygrid {
namespace {

// A double holds a float exactly when its 29 low mantissa bits are zero and it is in float's
// normal range (the scenes here have no subnormal coordinates).
bool isFloat(double x) {
  if (x == 0) return true;
  const double a = std::abs(x);
  return a >= double(FLT_MIN) && a <= double(FLT_MAX) && (std::bit_cast<std::uint64_t>(x) & ((1ull << 29) - 1)) == 0;
}
bool isFloat(const Vec3& v) { return isFloat(v.x) && isFloat(v.y) && isFloat(v.z); }

TriangleDesc triangle(Vec3 a, Vec3 b, Vec3 c) {
  TriangleDesc t;
  t.v[0].position = a;
  t.v[1].position = b;
  t.v[2].position = c;
  return t;
}

// Coordinates that are not floats (tenths), a floor, a few triangles and spheres, and a light.
SceneDesc tenthsScene() {
  SceneDesc desc;
  desc.triangles.push_back(triangle({-3.1, -0.1, -3.1}, {3.1, -0.1, -3.1}, {3.1, -0.1, 3.1}));
  desc.triangles.push_back(triangle({-3.1, -0.1, -3.1}, {3.1, -0.1, 3.1}, {-3.1, -0.1, 3.1}));
  for (int i = 0; i < 5; ++i) {
    const double x = -1.3 + 0.7 * i;
    desc.triangles.push_back(triangle({x, 0.1, 0.3}, {x + 0.5, 0.1, 0.3}, {x + 0.2, 0.9, 0.1}));
    desc.spheres.push_back(SphereDesc{{x + 0.1, 0.3, -0.7}, 0.3 + 0.01 * i});
  }
  LightDesc light;
  light.kind = LightKind::Point;
  light.position = {1.1, 3.3, 2.2};
  desc.lights.push_back(light);
  return desc;
}

TEST(BenchRays, PrimaryRaysAreTheCamerasAndTheOthersExactlyFloat) {
  SceneDesc desc = tenthsScene();
  roundGeometryToFloat(desc);
  for (const TriangleDesc& t : desc.triangles)
    for (const VertexDesc& v : t.v) EXPECT_TRUE(isFloat(v.position));
  for (const SphereDesc& s : desc.spheres) EXPECT_TRUE(isFloat(s.center) && isFloat(s.radius));

  const World world = World::build(desc);
  CameraDesc camera;  // looking down at the floor from off-float coordinates
  camera.eye = {0.3, 4.1, 5.3};
  camera.dir = Vec3{0, -0.1, 0} - camera.eye;
  camera.halfAngle = 0.4;
  const BenchRays rays = makeBenchRays(world, camera, 64, 48, 1);
  ASSERT_GT(rays.secondary.size(), 500u);
  ASSERT_EQ(rays.shadow.size(), rays.secondary.size());
  // The renderer's own rays, bit for bit: the peer rounds them to float where they enter it.
  const Camera renderer(camera, 64, 48);
  ASSERT_EQ(rays.primary.size(), 64u * 48u);
  std::size_t differ = 0, offFloat = 0;
  for (std::size_t i = 0; i < rays.primary.size(); ++i) {
    const Ray r = renderer.pixelCentreRay(int(i % 64), int(i / 64));
    const Ray& b = rays.primary.rays[i];
    differ += std::bit_cast<std::uint64_t>(r.origin.x) != std::bit_cast<std::uint64_t>(b.origin.x) ||
              std::bit_cast<std::uint64_t>(r.origin.y) != std::bit_cast<std::uint64_t>(b.origin.y) ||
              std::bit_cast<std::uint64_t>(r.origin.z) != std::bit_cast<std::uint64_t>(b.origin.z) ||
              std::bit_cast<std::uint64_t>(r.dir.x) != std::bit_cast<std::uint64_t>(b.dir.x) ||
              std::bit_cast<std::uint64_t>(r.dir.y) != std::bit_cast<std::uint64_t>(b.dir.y) ||
              std::bit_cast<std::uint64_t>(r.dir.z) != std::bit_cast<std::uint64_t>(b.dir.z);
    offFloat += !isFloat(b.dir);
    EXPECT_EQ(rays.primary.pixel[i], i);
  }
  EXPECT_EQ(differ, 0u) << "primary rays are not the renderer's";
  EXPECT_GT(offFloat, rays.primary.size() / 2) << "primary rays were rounded to float";
  // Shadow and secondary rays keep their pixel, in pixel order.
  for (std::size_t i = 1; i < rays.secondary.size(); ++i)
    ASSERT_LT(rays.secondary.pixel[i - 1], rays.secondary.pixel[i]);
  for (const BenchRaySet* set : {&rays.shadow, &rays.secondary}) {
    std::size_t notFloat = 0;
    for (const Ray& r : set->rays) notFloat += !isFloat(r.origin) || !isFloat(r.dir);
    EXPECT_EQ(notFloat, 0u) << benchRayKindName(set->kind) << " rays";
  }
}

TEST(BenchRays, PacketsArePixelBlocksOfTheSetsRays) {
  // A 6x3 image; the set has rays for the pixels of one diagonal-ish pattern only.
  BenchRaySet set;
  set.kind = BenchRayKind::Shadow;
  const std::uint32_t pixels[] = {0, 5, 7, 8, 13};
  for (std::uint32_t p : pixels) {
    set.rays.push_back(Ray{{double(p), 0, 0}, {0, 0, 1}});
    set.tmax.push_back(1.0 + p);
    set.pixel.push_back(p);
  }
  const std::uint32_t no = BenchPackets::kNoRay;
  // 4x2 blocks: (0..3, 0..1), (4..5 + 2 outside, 0..1), (0..3, 2), (4..5, 2): the last is empty.
  const BenchPackets p8 = makeBenchPackets(set, 6, 3, 4, 2);
  ASSERT_EQ(p8.lanes(), 8u);
  ASSERT_EQ(p8.packets(), 3u);
  const std::vector<std::uint32_t> expected = {
      0,  no, no, no, no, 2,  3,  no,  // pixels 0..3, then 6..9
      no, 1,  no, no, no, no, no, no,  // pixels 4, 5 and two outside, then 10, 11 and two outside
      no, 4,  no, no, no, no, no, no,  // pixels 12..15, then a row outside
  };
  EXPECT_EQ(p8.index, expected);
  EXPECT_EQ(p8.mask(0, 0, 8), 0b01100001u);
  EXPECT_EQ(p8.mask(1, 0, 8), 0b10u);
  for (std::size_t k = 0; k < p8.index.size(); ++k) {
    const std::size_t source =
        p8.index[k] != no ? p8.index[k] : p8.index[k / 8 * 8 + std::size_t(std::countr_zero(p8.mask(k / 8, 0, 8)))];
    EXPECT_EQ(p8.rays[k].origin.x, set.rays[source].origin.x) << "lane " << k;
    EXPECT_EQ(p8.tmax[k], set.tmax[source]) << "lane " << k;
  }
  // 4x4 blocks: two, their halves the 4x2 blocks above.
  const BenchPackets p16 = makeBenchPackets(set, 6, 3, 4, 4);
  ASSERT_EQ(p16.packets(), 2u);
  EXPECT_EQ(p16.mask(0, 0, 8), p8.mask(0, 0, 8));
  EXPECT_EQ(p16.mask(0, 8, 8), p8.mask(2, 0, 8));
  EXPECT_EQ(p16.mask(1, 0, 8), p8.mask(1, 0, 8));
  EXPECT_EQ(p16.mask(1, 8, 8), 0u);
}

double sineAt(const TriangleDesc& t, int k) {
  const Vec3 a = t.v[(k + 1) % 3].position - t.v[k].position, b = t.v[(k + 2) % 3].position - t.v[k].position;
  return length(cross(a, b)) / (length(a) * length(b));
}

TEST(BenchRays, WidestCornerFirstTurnsOnlyNarrowCornersAndKeepsTheTriangle) {
  SceneDesc desc;
  // A cylinder facet's half: 1 long, 0.007 wide, the 0.4° corner first.
  desc.triangles.push_back(triangle({0, 0, 0}, {1, 0, 0}, {1, 0.007, 0}));
  desc.triangles.push_back(triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));  // 90° first: kept
  desc.triangles.push_back(triangle({0, 0, 0}, {1, 0, 0}, {1, 1, 0}));  // 45° first: kept
  for (TriangleDesc& t : desc.triangles)
    for (int k = 0; k < 3; ++k) {
      t.v[k].normal = t.v[k].position + Vec3{0, 0, 1};
      t.v[k].uv = {double(k), 0.5};
    }
  const SceneDesc before = desc;
  putWidestCornerFirst(desc);

  for (std::size_t i = 0; i < desc.triangles.size(); ++i) {
    const TriangleDesc &a = before.triangles[i], &b = desc.triangles[i];
    int shift = -1;  // b is a turned by `shift` corners, attributes travelling with positions
    for (int s = 0; s < 3; ++s) {
      bool same = true;
      for (int k = 0; k < 3; ++k) {
        const VertexDesc &x = a.v[(k + s) % 3], &y = b.v[k];
        same = same && x.position == y.position && x.normal == y.normal && x.uv.x == y.uv.x && x.uv.y == y.uv.y;
      }
      if (same) shift = s;
    }
    ASSERT_GE(shift, 0) << "triangle " << i << " is not a rotation of the original";
    if (i == 0) {
      EXPECT_NE(shift, 0);
      EXPECT_GE(sineAt(b, 0), sineAt(b, 1));
      EXPECT_GE(sineAt(b, 0), sineAt(b, 2));
    } else {
      EXPECT_EQ(shift, 0) << "triangle " << i << " has no narrow corner first and must stay as it is";
    }
  }
}

TEST(BenchRays, ArbitrationSaysWhichPeerDiffersFromTheBruteForce) {
  SceneDesc desc;
  desc.triangles.push_back(triangle({-1, -1, 0}, {1, -1, 0}, {0, 1, 0}));
  const World world = World::build(desc);
  BenchRaySet set;
  set.kind = BenchRayKind::Secondary;
  for (int i = 0; i < 6; ++i) {
    set.rays.push_back(Ray{{0.1 * i - 0.3, -0.2, -2}, {0, 0, 1}});  // all hit at t = 2
    set.tmax.push_back(kInfinity);
  }
  BenchResults ours(set.size(), 2.0), theirs(set.size(), 2.0);
  theirs[1] = 2.001;      // t beyond 1e-4 relative
  theirs[2] = kInfinity;  // a miss
  ours[3] = 2.5;          // raygrid wrong, the peer right
  theirs[4] = 2.00001;    // within the rule: not a disagreement
  const BenchArbitration all = arbitrate(world, set, ours, theirs, 100);
  EXPECT_EQ(all.judged, 3u);
  EXPECT_EQ(all.raygridWrong, 1u);
  EXPECT_EQ(all.peerWrong, 2u);
  const BenchArbitration first = arbitrate(world, set, ours, theirs, 1);
  EXPECT_EQ(first.judged, 1u);
  EXPECT_EQ(first.peerWrong, 1u);

  BenchRaySet shadow = set;
  shadow.kind = BenchRayKind::Shadow;
  BenchResults occluded(set.size(), 1.0), unoccluded(set.size(), 1.0);
  unoccluded[0] = kInfinity;
  const BenchArbitration s = arbitrate(world, shadow, occluded, unoccluded, 100);
  EXPECT_EQ(s.judged, 1u);
  EXPECT_EQ(s.raygridWrong, 0u);
  EXPECT_EQ(s.peerWrong, 1u);
}

}  // namespace
}  // namespace raygrid
