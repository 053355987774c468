// World::build: the parallel build gives the same World as one thread, bit for bit, and the
// compact shading data (normals and texture coordinates stored only when a scene has them)
// gives the surface points that storing every vertex's would.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include <tbb/global_control.h>

#include "raygrid/accel/world.h"
#include "raygrid/math/random.h"

namespace raygrid {
namespace {

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same(const Vec3& a, const Vec3& b) { return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z); }
bool same(const Vec2& a, const Vec2& b) { return same(a.x, b.x) && same(a.y, b.y); }

// Enough triangles and spheres for many parallel tasks, with every kind of shading input:
// normals on all, some or no vertices; texture coordinates given, partly given or absent; ellipsoids.
SceneDesc mixedScene(std::size_t n, bool withNormals, bool withUv) {
  SceneDesc desc;
  desc.materials.resize(3);
  const RandomStream rs = RandomStream::make(5, 0, 0, 0);
  std::uint32_t k = 0;
  const auto next = [&] { return rs.uniform(k++) * 2 - 1; };
  for (std::size_t i = 0; i < n; ++i) {
    TriangleDesc t;
    const Vec3 c{next() * 10, next() * 10, next() * 10};
    for (VertexDesc& v : t.v) {
      v.position = c + Vec3{next(), next(), next()} * 0.3;
      if (withNormals && i % 3 != 0 && (i % 3 == 1 || &v != &t.v[1])) v.normal = {next(), next(), 1.5};
      if (withUv && i % 4 != 0) v.uv = {next(), next()};
    }
    t.hasUv = withUv && i % 4 == 1;
    t.material = int(i % 5) - 1;  // -1 and 3 are both the default material
    desc.triangles.push_back(t);
  }
  for (std::size_t i = 0; i < n / 2; ++i) {
    SphereDesc s;
    s.center = {next() * 10, next() * 10, next() * 10};
    s.radius = 0.1 + 0.2 * (next() + 1);
    s.material = int(i % 4);
    s.ellipsoid = i % 7 == 0;
    if (s.ellipsoid) s.linear[0][1] = 0.3, s.linear[2][2] = 1.7;
    desc.spheres.push_back(s);
  }
  return desc;
}

World buildOnThreads(const SceneDesc& desc, int threads) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  return World::build(desc);
}

void expectSameSurfaces(const World& a, const World& b, const char* what) {
  int mismatches = 0;
  for (std::uint32_t i = 0; i < a.triangles().size(); ++i) {
    const Triangle &ta = a.triangles()[i], &tb = b.triangles()[i];
    mismatches += !same(ta.p0, tb.p0) || !same(ta.e1, tb.e1) || !same(ta.e2, tb.e2);
    const Ray r{ta.p0 + (ta.e1 + ta.e2) * 0.3 + Vec3{0, 0, 2}, {0, 0, -1}};
    const Hit h{2.0, {PrimKind::Triangle, i}, 0.3, 0.3};
    const SurfacePoint sa = a.surface(r, h), sb = b.surface(r, h);
    mismatches += !same(sa.p, sb.p) || !same(sa.ng, sb.ng) || !same(sa.ns, sb.ns) || !same(sa.uv, sb.uv) ||
                  sa.hasUv != sb.hasUv || sa.material != sb.material || !same(sa.offsetScale, sb.offsetScale);
  }
  for (std::uint32_t i = 0; i < a.spheres().size(); ++i) {
    const Sphere &sa = a.spheres()[i], &sb = b.spheres()[i];
    mismatches += !same(sa.center, sb.center) || !same(sa.radius, sb.radius) || sa.ellipsoid != sb.ellipsoid;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) mismatches += !same(sa.inv[r][c], sb.inv[r][c]);
    const Ray ray{sa.center + Vec3{0, 0, 5}, {0, 0, -1}};
    const Hit h{4.0, {PrimKind::Sphere, i}, 0, 0};
    mismatches += a.surface(ray, h).material != b.surface(ray, h).material;
  }
  EXPECT_EQ(mismatches, 0) << what;
  EXPECT_TRUE(same(a.bounds().lo, b.bounds().lo) && same(a.bounds().hi, b.bounds().hi)) << what;
  EXPECT_EQ(a.geometryBytes(), b.geometryBytes()) << what;
}

TEST(WorldBuild, ParallelBuildEqualsOneThreadBitForBit) {
  for (bool normals : {false, true})
    for (bool uv : {false, true}) {
      const SceneDesc desc = mixedScene(50000, normals, uv);
      const World one = buildOnThreads(desc, 1), all = buildOnThreads(desc, 8);
      expectSameSurfaces(one, all, normals ? (uv ? "normals, uv" : "normals") : (uv ? "uv" : "flat"));
    }
}

// What surface() gave when every triangle stored three normals (the face normal where a vertex
// has none) and three texture coordinates.
TEST(WorldBuild, SurfaceEqualsStoringEveryVertexsNormalAndUv) {
  const SceneDesc desc = mixedScene(3000, true, true);
  const World world = World::build(desc);
  int mismatches = 0;
  for (std::uint32_t i = 0; i < desc.triangles.size(); ++i) {
    const TriangleDesc& td = desc.triangles[i];
    const Triangle& tri = world.triangles()[i];
    const double u = 0.25, v = 0.5, w = 1 - u - v;
    const Vec3 face = tri.faceNormal();
    Vec3 n[3];
    for (int k = 0; k < 3; ++k) n[k] = lengthSquared(td.v[k].normal) > 0 ? normalize(td.v[k].normal) : face;
    Vec3 ns = normalize(n[0] * w + n[1] * u + n[2] * v);
    if (dot(ns, face) < 0) ns = -ns;
    const Vec2 uv = td.v[0].uv * w + td.v[1].uv * u + td.v[2].uv * v;
    const SurfacePoint sp =
        world.surface(Ray{tri.p0 + Vec3{0, 0, 1}, {0, 0, -1}}, Hit{1, {PrimKind::Triangle, i}, u, v});
    mismatches += !same(sp.ns, ns) || !same(sp.uv, uv) || sp.hasUv != td.hasUv;
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(WorldBuild, FlatUntexturedScenesStoreNoNormalsOrCoordinates) {
  const SceneDesc flat = mixedScene(1000, false, false), smooth = mixedScene(1000, true, true);
  const World a = World::build(flat), b = World::build(smooth);
  // Triangle + 16 bytes of shading each, against + 72 of normals + 48 of coordinates.
  EXPECT_EQ(b.geometryBytes() - a.geometryBytes(), 1000 * (3 * sizeof(Vec3) + 3 * sizeof(Vec2)));
}

}  // namespace
}  // namespace raygrid

namespace raygrid {
namespace {

// An exact cone from the SceneDesc (after the spheres, in their slot): the World hits it where the
// cone's own test does, and its surface point lies on the side with the cone's normal and
// (angle, height) coordinates.
TEST(WorldBuild, ExactConesFollowTheSpheresAndShadeAsCones) {
  SceneDesc desc;
  desc.spheres.push_back(SphereDesc{{5, 0, 0}, 0.5, -1, false, {}});
  desc.cones.push_back(ConeDesc{{0, 0, 0}, 1.0, {0, 2, 0}, 0.5, -1});
  const World world = World::build(desc);
  ASSERT_EQ(world.spheres().size(), 2u);
  EXPECT_FALSE(world.spheres()[0].cone);
  ASSERT_TRUE(world.spheres()[1].cone);
  // At height 1 the radius is 0.75: a ray along −x from x = 3 meets it at t = 2.25.
  const Ray r{{3, 1, 0}, {-1, 0, 0}};
  const auto h = world.intersect(r, kInfinity);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->prim.kind, PrimKind::Sphere);
  EXPECT_EQ(h->prim.index, 1u);
  EXPECT_NEAR(h->t, 2.25, 1e-12);
  const auto brute = world.intersectBruteForce(r, kInfinity);
  ASSERT_TRUE(brute);
  EXPECT_EQ(brute->t, h->t);
  const SurfacePoint sp = world.surface(r, *h);
  EXPECT_NEAR(sp.p.x, 0.75, 1e-12);
  EXPECT_NEAR(sp.p.y, 1, 1e-12);
  // The side narrows by 0.5 over a height of 2: the outward normal tilts up by atan(1/4).
  EXPECT_NEAR(sp.ng.x, 4 / std::sqrt(17.0), 1e-12);
  EXPECT_NEAR(sp.ng.y, 1 / std::sqrt(17.0), 1e-12);
  EXPECT_TRUE(sp.hasUv);
  EXPECT_NEAR(sp.uv.y, 0.5, 1e-12);  // half way up
  EXPECT_GE(sp.uv.x, 0.0);
  EXPECT_LE(sp.uv.x, 1.0);
  EXPECT_GT(sp.offsetScale, 2.0);  // the apex rim's centre is at height 2
}

}  // namespace
}  // namespace raygrid
