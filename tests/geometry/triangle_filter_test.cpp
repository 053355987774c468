// The float filter against the exact double test: it may drop a triangle only where the double
// test misses, at every scale the bound holds for (and passes everything beyond it), while still
// dropping most misses; and grids that filter answer bit for bit as grids that do not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "../accel/grid/test_scenes.h"
#include "quad_of.h"
#include "raygrid/accel/grid/grid.h"
#include "raygrid/geometry/ray_offset.h"
#include "raygrid/geometry/triangle_filter.h"

namespace raygrid {
namespace {

using testing::Draw;

Triangle scaled(const Triangle& t, double s, const Vec3& shift) {
  return Triangle{t.p0 * s + shift, t.e1 * s, t.e2 * s};
}

struct FilterCount {
  int hits = 0, misses = 0, droppedMisses = 0;
};

// Eight triangles against one ray through the filter and through the double test; fails on a
// dropped hit.
// Misses are counted on the lanes set in `counted`.
void checkEight(const Triangle (&t)[8], const Ray& r, double tmax, FilterCount& count, unsigned counted = 0xff) {
  const Triangle(&lo)[4] = reinterpret_cast<const Triangle(&)[4]>(t[0]);
  const Triangle(&hi)[4] = reinterpret_cast<const Triangle(&)[4]>(t[4]);
  TriangleQuadFloat a, b;
  fillTriangleQuadFloat(quadOf(lo), a);
  fillTriangleQuadFloat(quadOf(hi), b);
  const double o[3] = {r.origin.x, r.origin.y, r.origin.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
  const FilterRay fr = makeFilterRay(o, d);
  const int mask = fr.use ? filterTriangleQuadsAvx(a, b, fr, tmax) : 0xff;
  for (int k = 0; k < 8; ++k) {
    double st, su, sv;
    const bool hit = intersectTriangle(t[k], r, 0, tmax, st, su, sv);
    if (hit) {
      ++count.hits;
      ASSERT_TRUE(mask >> k & 1) << "a hit dropped: lane " << k << " t " << st << " u " << su << " v " << sv << " tmax "
                                 << tmax;
    } else if (counted >> k & 1) {
      ++count.misses;
      count.droppedMisses += !(mask >> k & 1);
    }
  }
}

// Rays through vertices and edges, segments, points, infinite and NaN edges, rays in the plane,
// t just below tmax, at scales from 10⁻⁶ to 10⁸ and 40 km from the origin.
TEST(TriangleFilter, NeverDropsAHitOfTheDoubleTest) {
  if (!cpuHasAvx()) GTEST_SKIP() << "this processor has no AVX: there is no float filter";
  Draw d(77);
  for (const double scale : {1e-6, 1.0, 1e3, 1e8}) {
    for (const Vec3 shift : {Vec3{0, 0, 0}, Vec3{0, 40000, 0}, Vec3{-3e4, 4e4, 2e4}}) {
      FilterCount count;
      for (int i = 0; i < 6000; ++i) {
        const Ray unit{d.inBox(Box{{-2, -2, -2}, {2, 2, 2}}), d.direction() * d.range(0.1, 10)};
        Triangle t[8];
        // Lanes 0–3 hold ordinary triangles, whose misses the filter is to drop; lanes 4–7 any kind.
        for (int k = 0; k < 8; ++k)
          t[k] = scaled(testing::drawTriangle(d, unit, k < 4 ? 0 : int(d.uniform() * 8)), scale, shift);
        const Ray r{unit.origin * scale + shift, unit.dir};
        double tmax = d.uniform() < 0.3 ? std::numeric_limits<double>::infinity() : d.range(0.05, 3) * scale;
        // A third of the rays get tmax just past, at or just before a lane's own hit, as a nearest-hit
        // walk's limit does after its first hit.
        double st, su, sv;
        const int k = int(d.uniform() * 8);
        if (d.uniform() < 0.33 && intersectTriangle(t[k], r, 0, tmax, st, su, sv)) {
          const double pick = d.uniform();
          tmax = pick < 0.33 ? std::nextafter(st, 1e300) : (pick < 0.66 ? st : std::nextafter(st, 0.0));
        }
        checkEight(t, r, tmax, count, 0x0f);
        if (::testing::Test::HasFatalFailure()) return;
      }
      EXPECT_GT(count.hits, 1000) << "scale " << scale << " shift " << shift.y;
      // The filter must do its job where float resolves the triangles: nearly every miss of an
      // ordinary triangle dropped; at 40 km, triangles of 1 a good part; of 10⁻⁶ (below float's
      // resolution there) none needs be.
      const double dropped = double(count.droppedMisses) / count.misses;
      if (shift.y == 0 || scale >= 1000) {
        EXPECT_GT(dropped, 0.99) << "scale " << scale << " shift " << shift.y;
      } else if (scale >= 1) {
        EXPECT_GT(dropped, 0.5) << "scale " << scale << " shift " << shift.y;
      }
    }
  }
}

// Rays leaving a point of a triangle, pushed off as the renderer pushes them (ray_offset.h), in
// every direction: the hit on the very triangle they leave, if the double test finds one, stays.
TEST(TriangleFilter, KeepsTheHitsOfRaysLeavingTheSurface) {
  if (!cpuHasAvx()) GTEST_SKIP() << "this processor has no AVX: there is no float filter";
  Draw d(78);
  for (const Vec3 shift : {Vec3{0, 0, 0}, Vec3{0, 40000, 0}}) {
    FilterCount count;
    for (int i = 0; i < 20000; ++i) {
      Triangle t[8];
      for (auto& tri : t)
        tri = Triangle::fromVertices(d.inBox(Box{{-1, -1, -1}, {1, 1, 1}}) + shift,
                                     d.inBox(Box{{-1, -1, -1}, {1, 1, 1}}) + shift,
                                     d.inBox(Box{{-1, -1, -1}, {1, 1, 1}}) + shift);
      const Triangle& own = t[int(d.uniform() * 8)];
      const double b1 = d.uniform(), b2 = d.uniform() * (1 - b1);
      const Vec3 p = own.p0 + own.e1 * b1 + own.e2 * b2, ng = cross(own.e1, own.e2);
      const Vec3 dir = d.direction();
      // Pushed off, not pushed off, and pushed to the wrong side (a hit at t ≈ 0).
      const double push = d.uniform();
      const Vec3 o = push < 0.33 ? offsetRayOrigin(p, ng, dir, maxComponent(vabs(own.p0)))
                                 : (push < 0.66 ? p : offsetRayOrigin(p, ng, -dir, maxComponent(vabs(own.p0))));
      checkEight(t, Ray{o, dir}, d.uniform() < 0.5 ? std::numeric_limits<double>::infinity() : d.range(1e-9, 4), count);
      if (::testing::Test::HasFatalFailure()) return;
    }
    std::printf("shift %g: %d hits, %d of %d misses dropped\n", shift.y, count.hits, count.droppedMisses, count.misses);
    EXPECT_GT(count.hits, 5000) << shift.y;
    // 40 km out float resolves these unit triangles coarsely: fewer misses are proven.
    EXPECT_GT(count.droppedMisses, count.misses * (shift.y == 0 ? 8 : 1) / 10) << shift.y;
  }
}

// Beyond the bound's range the filter is not asked (the ray) or passes (the triangle).
TEST(TriangleFilter, PassesEverythingOutsideItsRange) {
  const double far[3] = {2 * kFilterRange, 0, 0}, near[3] = {0, 0, 0}, dir[3] = {0, 0, 1}, tiny[3] = {0, 0, 1e-31};
  EXPECT_FALSE(makeFilterRay(far, dir).use);
  EXPECT_FALSE(makeFilterRay(near, tiny).use);
  EXPECT_TRUE(makeFilterRay(near, dir).use);
  if (!cpuHasAvx()) GTEST_SKIP() << "this processor has no AVX: there is no float filter";
  // Four triangles far off the ray, one of them beyond the range: only that one passes.
  Triangle t[4];
  for (int k = 0; k < 4; ++k) t[k] = Triangle::fromVertices({10, 10, 1}, {11, 10, 1}, {10, 11, 1});
  t[2] = Triangle::fromVertices({3 * kFilterRange, 10, 1}, {11, 10, 1}, {10, 11, 1});
  TriangleQuadFloat f;
  fillTriangleQuadFloat(quadOf(t), f);
  EXPECT_EQ(filterTriangleQuadsAvx(f, f, makeFilterRay(near, dir), 100) & 0xf, 0x4);
}

// A mesh 40 km from the origin, in blocks (one leaf, and a fine grid), with the filter and
// without it: the same hits bit for bit as the brute force, for rays from outside and from its
// own surface.
TEST(TriangleFilter, GridsThatFilterAnswerAsGridsThatDoNot) {
  if (!cpuHasAvx()) GTEST_SKIP() << "this processor has no AVX: there is no float filter";
  for (const Vec3 shift : {Vec3{0, 0, 0}, Vec3{0, 40000, 0}}) {
    testing::GeneratedScene scene = testing::denseMesh(24, 0);
    for (Triangle& t : scene.triangles) t.p0 = t.p0 + shift;
    for (const GridResolution res : {GridResolution{1, 1, 1}, GridResolution{3, 3, 3}, GridResolution{}}) {
      GridSettings settings{res};
      ::setenv("RAYGRID_FLOAT_FILTER", "1", 1);
      Grid filtered;
      filtered.build(scene.triangles, scene.spheres, settings);
      ::unsetenv("RAYGRID_FLOAT_FILTER");
      Grid exact;  // the default: the double blocks alone
      exact.build(scene.triangles, scene.spheres, settings);
      ASSERT_GT(filtered.occupancy().leafBlocks, 0u) << res.str();
      ASSERT_GT(filtered.occupancy().leafBlockBytes, exact.occupancy().leafBlockBytes) << "no float copies";
      auto rays = testing::adversarialRays(filtered.bounds(), 5, 5, 5, 3000, 7);
      // And from the surface: from each hit, pushed off, towards the mesh's centre and away.
      const std::size_t outside = rays.size();
      for (std::size_t i = 0; i < outside; ++i) {
        const auto h = exact.intersect(rays[i].ray, rays[i].tmax, nullptr);
        if (!h) continue;
        const Triangle& t = scene.triangles[h->prim.index];
        const Vec3 p = rays[i].ray.at(h->t), ng = cross(t.e1, t.e2);
        for (const Vec3 dir : {normalize(shift - p), normalize(p - shift), rays[i].ray.dir})
          rays.push_back({Ray{offsetRayOrigin(p, ng, dir, maxComponent(vabs(t.p0))), dir},
                          std::numeric_limits<double>::infinity()});
      }
      int hits = 0;
      TraversalStats sf, se;
      for (const auto& [ray, tmax] : rays) {
        const auto a = filtered.intersect(ray, tmax, &sf), b = exact.intersect(ray, tmax, &se);
        const auto brute = testing::bruteForce(scene.triangles, scene.spheres, ray, tmax);
        ASSERT_EQ(a.has_value(), brute.has_value()) << res.str() << " shift " << shift.y;
        ASSERT_EQ(b.has_value(), brute.has_value());
        ASSERT_EQ(filtered.occluded(ray, tmax, nullptr), brute.has_value());
        if (!brute) continue;
        ++hits;
        EXPECT_TRUE(a->prim == brute->prim && a->t == brute->t && a->u == brute->u && a->v == brute->v) << res.str();
      }
      EXPECT_GT(hits, 1000) << res.str();
      // The filter spares double tests: fewer of them than without it (40 km out, float's
      // resolution is coarser than these triangles, and every lane passes).
      if (shift.y == 0) {
        EXPECT_LT(sf.primTests * 10, se.primTests * 8) << res.str();
      }
    }
  }
}

}  // namespace
}  // namespace raygrid
