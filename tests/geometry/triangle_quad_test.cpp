// The AVX quad test against the scalar Möller–Trumbore test, lane by lane and bit for bit, and the
// grid with blocks against the grid without them (RAYGRID_SIMD=sse2) and the brute force.
#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <vector>

#include "../accel/grid/test_scenes.h"
#include "raygrid/accel/grid/grid.h"
#include "raygrid/geometry/triangle_quad.h"

namespace raygrid {
namespace {

using testing::Draw;

TriangleQuad quadOf(const Triangle (&t)[4]) {
  TriangleQuad q;
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 3; ++a) {
      q.e1[a][k] = t[k].e1[a];
      q.e2[a][k] = t[k].e2[a];
      q.p0[a][k] = t[k].p0[a];
    }
  return q;
}

TEST(GridTriangleQuad, AvxAnswersBitForBitAsTheScalarTest) {
  if (!cpuHasAvx()) GTEST_SKIP() << "this processor has no AVX: grids use the SSE2 pairs only";
  Draw d(2026);
  int hits = 0, checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Ray r{d.inBox(Box{{-2, -2, -2}, {2, 2, 2}}), d.direction() * d.range(0.1, 10)};
    Triangle t[4];
    for (auto& tri : t) tri = testing::drawTriangle(d, r, int(d.uniform() * 8));
    const double tmax = d.uniform() < 0.2 ? std::numeric_limits<double>::infinity() : d.range(0.05, 3);
    double qt[4], qu[4], qv[4];
    const int mask = intersectTriangleQuadAvx(
        quadOf(t), {{r.origin.x, r.origin.y, r.origin.z}, {r.dir.x, r.dir.y, r.dir.z}}, tmax, qt, qu, qv);
    for (int k = 0; k < 4; ++k) {
      double st = 0, su = 0, sv = 0;
      const bool hit = intersectTriangle(t[k], r, 0, tmax, st, su, sv);
      ++checked;
      ASSERT_EQ(hit, (mask >> k & 1) != 0) << "ray " << i << " lane " << k;
      if (hit) {
        ++hits;
        EXPECT_EQ(st, qt[k]);
        EXPECT_EQ(su, qu[k]);
        EXPECT_EQ(sv, qv[k]);
      }
    }
  }
  EXPECT_GT(hits, checked / 20) << "the set must exercise hits, not only misses";
}

// A mesh dense enough that a 1×1×1 grid and a coarse one hold leaves of many triangles.
TEST(GridTriangleQuad, GridsWithBlocksAnswerAsGridsWithoutAndAsTheBruteForce) {
  if (!cpuHasAvx()) GTEST_SKIP() << "this processor has no AVX: grids use the SSE2 pairs only";
  const testing::GeneratedScene scene = testing::denseMesh(24, 0);
  for (const GridResolution res : {GridResolution{1, 1, 1}, GridResolution{3, 3, 3}, GridResolution{}}) {
    GridSettings settings{res};
    Grid withBlocks;
    withBlocks.build(scene.triangles, scene.spheres, settings);
    ::setenv("RAYGRID_SIMD", "sse2", 1);
    Grid pairsOnly;
    pairsOnly.build(scene.triangles, scene.spheres, settings);
    ::unsetenv("RAYGRID_SIMD");
    ASSERT_GT(withBlocks.occupancy().leafBlocks, 0u) << res.str();
    ASSERT_EQ(pairsOnly.occupancy().leafBlocks, 0u) << res.str();
    int hits = 0;
    for (const auto& [ray, tmax] : testing::adversarialRays(withBlocks.bounds(), 5, 5, 5, 3000, 7)) {
      const auto a = withBlocks.intersect(ray, tmax, nullptr), b = pairsOnly.intersect(ray, tmax, nullptr);
      const auto brute = testing::bruteForce(scene.triangles, scene.spheres, ray, tmax);
      ASSERT_EQ(a.has_value(), brute.has_value());
      ASSERT_EQ(b.has_value(), brute.has_value());
      EXPECT_EQ(withBlocks.occluded(ray, tmax, nullptr), brute.has_value());
      if (!brute) continue;
      ++hits;
      EXPECT_TRUE(a->prim == brute->prim && a->t == brute->t && a->u == brute->u && a->v == brute->v) << res.str();
      EXPECT_TRUE(b->prim == brute->prim && b->t == brute->t && b->u == brute->u && b->v == brute->v) << res.str();
    }
    EXPECT_GT(hits, 300) << res.str();
  }
}

}  // namespace
}  // namespace raygrid
