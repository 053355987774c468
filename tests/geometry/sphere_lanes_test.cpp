// The round spheres' lane filter against intersectSphere: a ray it leaves out is one the exact
// test misses whatever the limits, over many scales, far from the origin, rays grazing the
// sphere, degenerate and non-finite directions; and it does leave out most plain misses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/sphere_lanes.h"

namespace raygrid {
namespace {

struct Draw {
  std::mt19937_64 engine{77};
  double in(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine); }
  Vec3 point(double half) { return {in(-half, half), in(-half, half), in(-half, half)}; }
  Vec3 unit() {
    for (;;) {
      const Vec3 v = point(1);
      if (lengthSquared(v) > 1e-4 && lengthSquared(v) <= 1) return normalize(v);
    }
  }
};

// A ray that passes the sphere at `offset` radii from its centre (1 grazes it), from `back` away.
Ray passing(Draw& draw, const Sphere& s, double offset, double back) {
  const Vec3 dir = draw.unit();
  Vec3 side = cross(dir, draw.unit());
  side = normalize(side);
  const Vec3 closest = s.center + side * (s.radius * offset);
  return Ray{closest - dir * (back * s.radius), dir * draw.in(0.5, 2)};  // not unit on purpose
}

TEST(SphereLanes, RaysLeftOutMissTheExactTest) {
  Draw draw;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int misses = 0, missesLeftOut = 0;
  for (int p = 0; p < 20000; ++p) {
    const double scale = std::pow(10.0, draw.in(-6, 8));
    Sphere s;
    s.center = draw.point(1) * scale + (p % 3 == 0 ? Vec3{4e4, -4e4, 4e4} : Vec3{});
    s.radius = scale * draw.in(0.1, 1);
    RayLanes lanes;
    Ray rays[RayLanes::kWidth];
    for (int k = 0; k < RayLanes::kWidth; ++k) {
      const int kind = (p + k) % 8;
      if (kind < 3)  // grazing: within a few ulps of tangent, either side
        rays[k] = passing(draw, s, 1 + draw.in(-1e-14, 1e-14), draw.in(-3, 3));
      else if (kind < 5)
        rays[k] = passing(draw, s, draw.in(0, 3), draw.in(-3, 3));
      else if (kind == 5)
        rays[k] = Ray{s.center + draw.point(3 * s.radius), draw.unit()};
      else if (kind == 6)
        rays[k] = Ray{s.center + draw.point(3 * s.radius), Vec3{}};  // no direction
      else
        rays[k] = Ray{s.center + draw.point(3 * s.radius), (p & 1) ? Vec3{kInf, 0, 1} : Vec3{std::nan(""), 1, 0}};
      for (int a = 0; a < 3; ++a) {
        lanes.o[a][k] = rays[k].origin[a];
        lanes.d[a][k] = rays[k].dir[a];
      }
    }
    const unsigned todo = p % 4 == 0 ? unsigned(draw.in(0, 65536)) : 0xffffu;
    const unsigned kept = roundSphereMayHit(s.center.x, s.center.y, s.center.z, s.radius, lanes, todo);
    ASSERT_EQ(kept & ~todo, 0u) << "a lane outside todo came back";
    for (int k = 0; k < RayLanes::kWidth; ++k) {
      if (!(todo >> k & 1)) continue;
      double t;
      const bool hit = intersectSphere(s, rays[k], -kInf, kInf, t);
      if (!(kept >> k & 1)) {
        ASSERT_FALSE(hit) << "packet " << p << " lane " << k << ": left out, but the exact test hits";
      }
      if (!hit && (p + k) % 8 >= 3 && (p + k) % 8 < 5) {
        ++misses;
        missesLeftOut += !(kept >> k & 1);
      }
    }
  }
  ASSERT_GT(misses, 1000);
  if (!sphereLanesAvailable()) GTEST_SKIP() << "no AVX-512 here: every ray goes to the exact test";
  // Plain misses (not grazing) are what the filter is for: nearly all of them are left out.
  EXPECT_GT(missesLeftOut, misses * 99 / 100);
}

}  // namespace
}  // namespace raygrid
