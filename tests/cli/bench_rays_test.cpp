// The bench's scene and ray preparation: float geometry and rays really are float (bit for bit,
// checked without a float conversion the compiler could fold), triangle corners are relabelled
// without changing the triangle, and disagreements are judged against the brute force.
#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>

#include "raygrid/accel/world.h"
#include "raygrid/cli/bench_rays.h"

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

TEST(BenchRays, RoundedGeometryAndEveryRayAreExactlyFloat) {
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
  for (const BenchRaySet* set : {&rays.primary, &rays.shadow, &rays.secondary}) {
    std::size_t notFloat = 0;
    for (const Ray& r : set->rays) notFloat += !isFloat(r.origin) || !isFloat(r.dir);
    EXPECT_EQ(notFloat, 0u) << benchRayKindName(set->kind) << " rays";
  }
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
