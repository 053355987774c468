// Open cone, frustum and cylinder: hits through the open ends, the other nappe, generator-parallel
// rays, a brute-force root search, normals, projection, the exact box and the conservative box test.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "raygrid/geometry/cone.h"

#include "shoot.h"

namespace raygrid {
namespace {

// The implicit function in its unsquared form, meaningful for 0 <= z <= height.
double implicit(const Cone& c, const Vec3& p) {
  const Vec3 q = p - c.base;
  const double z = dot(q, c.axis);
  return length(q - c.axis * z) - (c.baseRadius + (c.apexRadius - c.baseRadius) / c.height * z);
}

double zOf(const Cone& c, const Vec3& p) { return dot(p - c.base, c.axis); }

void perpendiculars(const Vec3& a, Vec3& u, Vec3& v) {
  u = normalize(cross(a, std::abs(a.x) < 0.5 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
  v = cross(a, u);
}

Vec3 surfacePoint(const Cone& c, double f, double phi) {
  Vec3 u, v;
  perpendiculars(c.axis, u, v);
  const double z = f * c.height;
  const double rad = c.baseRadius + (c.apexRadius - c.baseRadius) * f;
  return c.base + c.axis * z + (u * std::cos(phi) + v * std::sin(phi)) * rad;
}

Vec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Vec3 v;
  do v = {g(rng), g(rng), g(rng)};
  while (length(v) < 1e-3);
  return normalize(v);
}

// A random frustum along a random direction; every few a cylinder or a pointed cone.
Cone randomCone(std::mt19937_64& rng, int i) {
  std::uniform_real_distribution<double> u(0, 1);
  Cone c;
  c.base = Vec3{u(rng), u(rng), u(rng)} * 10 - Vec3(5);
  c.axis = randomUnit(rng);
  c.height = 0.5 + 3 * u(rng);
  c.baseRadius = 0.1 + 2 * u(rng);
  c.apexRadius = i % 3 == 1 ? c.baseRadius : (i % 3 == 2 ? 0 : 2 * u(rng));
  return c;
}

const Cone kCylinder = Cone::fromEnds({0, 0, 0}, 1, {0, 2, 0}, 1);
const Cone kPointed = Cone::fromEnds({0, 0, 0}, 1, {0, 1, 0}, 0);

TEST(Cone, FromEndsGivesAUnitAxisAndTheHeight) {
  const Cone c = Cone::fromEnds({1, 2, 3}, 2, {1, 2, 7}, 0.5);
  EXPECT_EQ(c.axis, Vec3(0, 0, 1));
  EXPECT_DOUBLE_EQ(c.height, 4);
  EXPECT_DOUBLE_EQ(c.maxRadius(), 2);
}

TEST(Cone, CylinderFromOutsideAndInside) {
  const auto t = shoot(kCylinder, Ray{{-5, 1, 0}, {1, 0, 0}});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 4);
  const auto inside = shoot(kCylinder, Ray{{0, 1, 0}, {1, 0, 0}});
  ASSERT_TRUE(inside);
  EXPECT_DOUBLE_EQ(*inside, 1);
  const auto scaled = shoot(kCylinder, Ray{{-5, 1, 0}, {8, 0, 0}});
  ASSERT_TRUE(scaled);
  EXPECT_DOUBLE_EQ(*scaled, 0.5);
}

TEST(Cone, CylinderEndsAreOpen) {
  EXPECT_FALSE(shoot(kCylinder, Ray{{0, -5, 0}, {0, 1, 0}}));          // along the axis
  EXPECT_FALSE(shoot(kCylinder, Ray{{0.5, -5, 0.2}, {0, 3, 0}}));      // parallel, inside
  EXPECT_FALSE(shoot(kCylinder, Ray{{-5, 2.5, 0}, {1, 0, 0}}));        // above the top
  EXPECT_FALSE(shoot(kCylinder, Ray{{-5, -0.5, 0}, {1, 0, 0}}));       // below the base
  EXPECT_FALSE(shoot(kCylinder, Ray{{-5, 1, 1.0000001}, {1, 0, 0}}));  // beside
  // Slanted in through the open top: (0.1 + 0.3t)² + (0.4t)² = 1, the root with y = 3 − t ≈ 1.13.
  const auto t = shoot(kCylinder, Ray{{0.1, 3, 0}, {0.3, -1, 0.4}});
  ASSERT_TRUE(t);
  const double expected = (-0.06 + std::sqrt(0.06 * 0.06 + 4 * 0.25 * 0.99)) / (2 * 0.25);
  EXPECT_NEAR(*t, expected, 1e-14);
  EXPECT_GT(3 - *t, 0);
  EXPECT_LT(3 - *t, 2);
}

TEST(Cone, AcceptsOnlyTheOpenInterval) {
  const Ray r{{-5, 1, 0}, {1, 0, 0}};
  EXPECT_FALSE(shoot(kCylinder, r, 0, 3.9));
  EXPECT_TRUE(shoot(kCylinder, r, 0, 4.0000001));
  const auto far = shoot(kCylinder, r, 4.1);
  ASSERT_TRUE(far);
  EXPECT_DOUBLE_EQ(*far, 6);
  EXPECT_FALSE(shoot(kCylinder, r, 6.1));
  // Starting on the wall going in: t = 0 is excluded, the far side is found.
  const auto across = shoot(kCylinder, Ray{{-1, 1, 0}, {1, 0, 0}});
  ASSERT_TRUE(across);
  EXPECT_DOUBLE_EQ(*across, 2);
  EXPECT_FALSE(shoot(kCylinder, Ray{{-5, 1, 0}, {-1, 0, 0}}));  // behind
}

TEST(Cone, RejectsNonFiniteAndZeroRays) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(shoot(kCylinder, Ray{{nan, 1, 0}, {1, 0, 0}}));
  EXPECT_FALSE(shoot(kCylinder, Ray{{-5, 1, 0}, {nan, 0, 0}}));
  EXPECT_FALSE(shoot(kCylinder, Ray{{-kInfinity, 1, 0}, {1, 0, 0}}));
  EXPECT_FALSE(shoot(kCylinder, Ray{{-5, 1, 0}, {kInfinity, 0, 0}}));
  EXPECT_FALSE(shoot(kCylinder, Ray{{-5, 1, 0}, {0, 0, 0}}));
}

TEST(Cone, PointedConeHitsOneNappeOnly) {
  const auto t = shoot(kPointed, Ray{{-5, 0.5, 0}, {1, 0, 0}});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 4.5);  // radius 0.5 at y = 0.5
  const auto back = shoot(kPointed, Ray{{-5, 0.5, 0}, {1, 0, 0}}, 4.6);
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(*back, 5.5);
  // At y = 1.5 the infinite double cone has radius 0.5 again, on the other nappe.
  EXPECT_FALSE(shoot(kPointed, Ray{{-5, 1.5, 0}, {1, 0, 0}}));
  EXPECT_FALSE(shoot(kPointed, Ray{{-5, -0.5, 0}, {1, 0, 0}}));
}

TEST(Cone, RayParallelToAGeneratorLineHitsOnce) {
  // Parallel to the generator (1, 0, 0)–(0, 1, 0): the quadratic's leading coefficient is 0.
  // In the axis' plane: 1 − 2t = −(1 − (−1 + 2t)) gives t = 0.75 at (−0.5, 0.5, 0).
  const auto t = shoot(kPointed, Ray{{1, -1, 0}, {-2, 2, 0}});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 0.75);
  // Off that plane: (1 − t)² + 0.09 = (2 − t)² gives t = 1.455.
  const auto off = shoot(kPointed, Ray{{1, -1, 0.3}, {-1, 1, 0}});
  ASSERT_TRUE(off);
  EXPECT_NEAR(*off, 1.455, 1e-14);
  EXPECT_FALSE(shoot(kPointed, Ray{{1, -1, 0.3}, {-1, 1, 0}}, 1.46));
  // A parallel line farther out meets only the nappe above the apex.
  EXPECT_FALSE(shoot(kPointed, Ray{{2, 0, 0}, {-1, 1, 0}}));
}

TEST(Cone, AccurateFromFarAway) {
  // 1e5 units away a naive quadratic loses most of a unit cylinder's digits.
  const Cone c = Cone::fromEnds({0, 0, -1e5}, 1, {0, 2, -1e5}, 0.5);
  const auto t = shoot(c, Ray{{0.3, 1, 0}, {0, 0, -1}});
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 1e5 - std::sqrt(0.75 * 0.75 - 0.09), 1e-9);
  const Ray slanted{{3e4, 2e4, 1e4}, Vec3{0.2, 0.7, -1e5} - Vec3{3e4, 2e4, 1e4}};
  const auto ts = shoot(c, slanted);
  ASSERT_TRUE(ts);
  EXPECT_NEAR(implicit(c, slanted.at(*ts)), 0, 1e-9);
}

// Roots of the implicit function along the ray restricted to 0 <= z <= h, found by marching and
// bisection: independent of the quadratic.
std::optional<double> bruteForce(const Cone& c, const Ray& r, double tmin) {
  const double zo = zOf(c, r.origin), zd = dot(r.dir, c.axis);
  double lo = tmin, hi = 20 / length(r.dir);  // origins are within 6 of the middle
  if (zd != 0) {
    double ta = -zo / zd, tb = (c.height - zo) / zd;
    if (ta > tb) std::swap(ta, tb);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
  } else if (zo < 0 || zo > c.height) {
    return std::nullopt;
  }
  if (!(lo < hi)) return std::nullopt;
  const int steps = 20000;
  const auto f = [&](double t) { return implicit(c, r.at(t)); };
  double ta = lo, fa = f(ta);
  for (int i = 1; i <= steps; ++i) {
    const double tb = lo + (hi - lo) * i / steps, fb = f(tb);
    if ((fa <= 0) != (fb <= 0)) {
      double a = ta, b = tb;
      for (int j = 0; j < 200 && a < b; ++j) {
        const double m = 0.5 * (a + b);
        if (m <= a || m >= b) break;
        if ((f(m) <= 0) == (fa <= 0))
          a = m;
        else
          b = m;
      }
      return 0.5 * (a + b);
    }
    ta = tb;
    fa = fb;
  }
  return std::nullopt;
}

TEST(Cone, MatchesABruteForceRootSearch) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(0, 1);
  int hits = 0, rays = 0;
  for (int ci = 0; ci < 30; ++ci) {
    const Cone c = randomCone(rng, ci);
    const Vec3 mid = c.base + c.axis * (0.5 * c.height);
    for (int ri = 0; ri < 150; ++ri, ++rays) {
      // Origins inside and around the cone; directions of lengths 0.01 to 100.
      const Vec3 origin = mid + randomUnit(rng) * (6 * u(rng));
      const Vec3 target = mid + randomUnit(rng) * (2.5 * u(rng));
      const Vec3 dir = normalize(target - origin) * std::pow(10.0, 4 * u(rng) - 2);
      const Ray r{origin, dir};
      const double tmin = ri % 4 == 0 ? 0.5 / length(dir) : 0;
      const auto expected = bruteForce(c, r, tmin);
      const auto got = shoot(c, r, tmin);
      ASSERT_EQ(expected.has_value(), got.has_value()) << "cone " << ci << " ray " << ri;
      if (!got) continue;
      ++hits;
      EXPECT_NEAR(*got, *expected, 1e-9 * std::max(std::abs(*expected), 1 / length(dir)))
          << "cone " << ci << " ray " << ri;
    }
  }
  EXPECT_EQ(rays, 4500);
  EXPECT_GT(hits, rays / 3);  // the comparison is about hits, not mostly misses
}

TEST(Cone, NormalsAreUnitOutwardAndPerpendicularToTheGenerator) {
  EXPECT_NEAR(length(kCylinder.normalAt({1, 1, 0}) - Vec3{1, 0, 0}), 0, 1e-15);
  EXPECT_NEAR(length(kCylinder.normalAt({0, 0.5, -1}) - Vec3{0, 0, -1}), 0, 1e-15);
  // Base radius 1 to apex 0: the normal tilts towards the apex, at 45°.
  const Vec3 n = kPointed.normalAt({0.5, 0.5, 0});
  EXPECT_NEAR(n.x, std::numbers::sqrt2 / 2, 1e-15);
  EXPECT_NEAR(n.y, std::numbers::sqrt2 / 2, 1e-15);
  // On the axis: finite and unit, never NaN.
  for (const Vec3& p : {Vec3{0, 1, 0}, Vec3{0, 0.5, 0}}) {
    EXPECT_NEAR(length(kPointed.normalAt(p)), 1, 1e-15);
    EXPECT_NEAR(length(kCylinder.normalAt(p)), 1, 1e-15);
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 3000; ++i) {
    const Cone c = randomCone(rng, i);
    const double f = u(rng), phi = 2 * std::numbers::pi * u(rng);
    const Vec3 p = surfacePoint(c, f, phi);
    const Vec3 generator = surfacePoint(c, 1, phi) - surfacePoint(c, 0, phi);
    const Vec3 ng = c.normalAt(p);
    const Vec3 q = p - c.base;
    const Vec3 radial = normalize(q - c.axis * dot(q, c.axis));
    ASSERT_NEAR(length(ng), 1, 1e-14);
    ASSERT_NEAR(dot(ng, normalize(generator)), 0, 1e-12);
    ASSERT_GT(dot(ng, radial), 0);
    const double k = (c.apexRadius - c.baseRadius) / c.height;
    ASSERT_NEAR(dot(ng, c.axis), -k / std::sqrt(1 + k * k), 1e-12);
  }
}

TEST(Cone, ProjectLandsOnTheSurfaceAtTheSameHeight) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 3000; ++i) {
    const Cone c = randomCone(rng, i);
    // Short of a pointed apex, so that the perturbation cannot cross the axis.
    const Vec3 p = surfacePoint(c, 0.9 * u(rng), 2 * std::numbers::pi * u(rng)) + randomUnit(rng) * (1e-3 * u(rng));
    const Vec3 s = c.project(p);
    ASSERT_NEAR(implicit(c, s), 0, 1e-12);
    ASSERT_NEAR(zOf(c, s), zOf(c, p), 1e-12);
    // Moving radially at the same z shifts by at most the perturbation times sqrt(1 + k²) <= 1 + |k|.
    ASSERT_LT(length(s - p), 1e-3 * (1 + std::abs(c.apexRadius - c.baseRadius) / c.height));
  }
  // A ray's hit point moved back onto the wall.
  const Ray r{{-5, 1, 0.3}, {0.7, 0.1, 0.05}};
  const auto t = shoot(kCylinder, r);
  ASSERT_TRUE(t);
  EXPECT_NEAR(implicit(kCylinder, kCylinder.project(r.at(*t))), 0, 1e-15);
  EXPECT_EQ(kPointed.project({0, 1, 0}), Vec3(0, 1, 0));  // on the axis: unchanged
}

// The rim point extreme along +e_i or −e_i: the rim centre plus r times the unit projection of
// ±e_i onto the rim's plane.
Vec3 rimExtreme(const Vec3& centre, const Vec3& axis, double radius, int i, double sign) {
  Vec3 e;
  e[i] = sign;
  const Vec3 inPlane = e - axis * dot(e, axis);
  return length(inPlane) > 0 ? centre + normalize(inPlane) * radius : centre;
}

TEST(Cone, BoundsHoldTheSurfaceAndAreTight) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Cone> cones = {kCylinder, kPointed, Cone::fromEnds({1, 2, 3}, 0.5, {1, 2, 3.5}, 2)};
  for (int i = 0; i < 20; ++i) cones.push_back(randomCone(rng, i));
  for (const Cone& c : cones) {
    const Box b = c.bounds();
    const double scale = maxComponent(vabs(c.base)) + c.height + c.maxRadius();
    const double tol = 1e-12 * scale;
    for (int s = 0; s < 2000; ++s) {
      const Vec3 p = surfacePoint(c, s % 10 == 0 ? 0 : (s % 10 == 1 ? 1 : u(rng)), 2 * std::numbers::pi * u(rng));
      ASSERT_TRUE(p.x >= b.lo.x - tol && p.x <= b.hi.x + tol && p.y >= b.lo.y - tol && p.y <= b.hi.y + tol &&
                  p.z >= b.lo.z - tol && p.z <= b.hi.z + tol);
    }
    const Vec3 apex = c.base + c.axis * c.height;
    for (int i = 0; i < 3; ++i) {
      const Vec3 hiBase = rimExtreme(c.base, c.axis, c.baseRadius, i, 1);
      const Vec3 hiApex = rimExtreme(apex, c.axis, c.apexRadius, i, 1);
      const Vec3 loBase = rimExtreme(c.base, c.axis, c.baseRadius, i, -1);
      const Vec3 loApex = rimExtreme(apex, c.axis, c.apexRadius, i, -1);
      // Along the axis a rim's extreme is the whole rim and the construction returns its centre.
      if (std::abs(c.axis[i]) < 1) {
        for (const Vec3& p : {hiBase, hiApex, loBase, loApex}) ASSERT_NEAR(implicit(c, p), 0, 1e-12);
      }
      EXPECT_NEAR(b.hi[i], std::max(hiBase[i], hiApex[i]), 1e-9 * scale);
      EXPECT_NEAR(b.lo[i], std::min(loBase[i], loApex[i]), 1e-9 * scale);
    }
  }
  // Along an axis the rims are flat discs in the box.
  const Box b = kCylinder.bounds();
  EXPECT_EQ(b.lo, Vec3(-1, 0, -1));
  EXPECT_EQ(b.hi, Vec3(1, 2, 1));
}

TEST(Cone, BoxOverlapNeverMissesASurfacePoint) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Cone> cones = {kCylinder, kPointed, Cone::fromEnds({0, 0, -1e5}, 1, {0, 2, -1e5}, 0.5)};
  for (int i = 0; i < 10; ++i) cones.push_back(randomCone(rng, i));
  for (const Cone& c : cones) {
    // Boxes around sampled points, of sizes 1e-9 to 10, the point anywhere inside or on a corner.
    std::vector<Vec3> samples;
    for (int s = 0; s < 3000; ++s) {
      const Vec3 p = surfacePoint(c, s % 10 == 0 ? 0 : (s % 10 == 1 ? 1 : u(rng)), 2 * std::numbers::pi * u(rng));
      samples.push_back(p);
      const double size = std::pow(10.0, 10 * u(rng) - 9);
      Box box;
      if (s % 7 == 0) {
        box.extend(p);
        box.extend(p + Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5} * size);
      } else {
        box.extend(p - Vec3{u(rng), u(rng), u(rng)} * size);
        box.extend(p + Vec3{u(rng), u(rng), u(rng)} * size);
      }
      ASSERT_TRUE(coneMayOverlapBox(c, box)) << "sample " << s;
    }
    // Random boxes near the cone: every rejected one holds none of the samples.
    const Box bounds = c.bounds();
    const Vec3 extent = bounds.size() + Vec3(1);
    int rejected = 0;
    for (int bi = 0; bi < 1500; ++bi) {
      const Vec3 corner = bounds.lo - Vec3(0.5) + Vec3{u(rng), u(rng), u(rng)} * extent;
      Box box;
      box.extend(corner);
      box.extend(corner + Vec3{u(rng), u(rng), u(rng)} * (0.6 * maxComponent(extent) * u(rng)));
      if (coneMayOverlapBox(c, box)) continue;
      ++rejected;
      for (const Vec3& p : samples) ASSERT_FALSE(box.contains(p)) << "box " << bi;
    }
    EXPECT_GT(rejected, 0);  // the check above was exercised
  }
}

TEST(Cone, BoxOverlapRejectsFarBoxes) {
  Box far;
  far.extend(Vec3{10, 10, 10});
  far.extend(Vec3{11, 12, 13});
  EXPECT_FALSE(coneMayOverlapBox(kCylinder, far));
  // A thin slab beside the cylinder: its bounding sphere reaches the wall, its box misses bounds().
  Box slab;
  slab.extend(Vec3{1.1, -10, -10});
  slab.extend(Vec3{1.2, 10, 10});
  EXPECT_FALSE(coneMayOverlapBox(kCylinder, slab));
  // Inside the bounds but beyond the narrow end of a tilted cone.
  const Cone c = Cone::fromEnds({0, 0, 0}, 2, {4, 4, 4}, 0);
  Box corner;
  corner.extend(Vec3{3.8, 3.8, -1.6});
  corner.extend(Vec3{3.9, 3.9, -1.4});
  ASSERT_TRUE(c.bounds().overlaps(corner));
  EXPECT_FALSE(coneMayOverlapBox(c, corner));
  // Touching a rim's extreme point still counts.
  Box touch;
  touch.extend(Vec3{1, 1, 0});
  touch.extend(Vec3{2, 1.5, 0.5});
  EXPECT_TRUE(coneMayOverlapBox(kCylinder, touch));
}

}  // namespace
}  // namespace raygrid
