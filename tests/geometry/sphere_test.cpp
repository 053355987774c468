// Sphere and ellipsoid intersection: outside, inside, tangent, behind, far away, unnormalized
// directions, and the ellipsoid's normal and reprojection.
#include <gtest/gtest.h>

#include "raygrid/geometry/sphere.h"

#include "shoot.h"

namespace raygrid {
namespace {

Sphere sphereAt(const Vec3& c, double r) {
  Sphere s;
  s.center = c;
  s.radius = r;
  return s;
}

TEST(SphereIntersect, FromOutsideGivesTheNearRoot) {
  const auto t = shoot(sphereAt({0, 0, 0}, 1), Ray{{0, 0, 5}, {0, 0, -1}});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 4);
}

TEST(SphereIntersect, FromInsideGivesTheFarRoot) {
  const auto t = shoot(sphereAt({0, 0, 0}, 1), Ray{{0, 0, 0.5}, {0, 0, -1}});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 1.5);
}

TEST(SphereIntersect, BehindTheOriginMisses) {
  EXPECT_FALSE(shoot(sphereAt({0, 0, 0}, 1), Ray{{0, 0, 5}, {0, 0, 1}}));
  EXPECT_FALSE(shoot(sphereAt({0, 0, 0}, 1), Ray{{0, 3, 5}, {0, 0, -1}}));  // beside
}

TEST(SphereIntersect, TangentRayTouchesOnce) {
  const auto t = shoot(sphereAt({0, 0, 0}, 1), Ray{{1, 0, 5}, {0, 0, -1}});
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 5, 1e-12);
  EXPECT_FALSE(shoot(sphereAt({0, 0, 0}, 1), Ray{{1 + 1e-9, 0, 5}, {0, 0, -1}}));
}

TEST(SphereIntersect, UnnormalizedDirectionUsesTheRaysParameter) {
  const auto t = shoot(sphereAt({0, 0, 0}, 1), Ray{{0, 0, 5}, {0, 0, -8}});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 0.5);
}

TEST(SphereIntersect, AccurateForASmallSphereFarAway) {
  // 1e5 units away the naive discriminant loses all of a unit sphere's digits.
  const Sphere s = sphereAt({0, 0, -1e5}, 1);
  const auto t = shoot(s, Ray{{0, 0, 0}, {0, 0, -1}});
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 1e5 - 1, 1e-9);
  const auto grazing = shoot(s, Ray{{0.999, 0, 0}, {0, 0, -1}});
  ASSERT_TRUE(grazing);
  EXPECT_NEAR(*grazing, 1e5 - std::sqrt(1 - 0.999 * 0.999), 1e-7);
  EXPECT_FALSE(shoot(s, Ray{{1.001, 0, 0}, {0, 0, -1}}));
  // A ray from far off at an angle: the hit point lies on the surface.
  const Ray slanted{{3e4, 2e4, 1e4}, normalize(Vec3{0.3, -0.2, 0} - Vec3{3e4, 2e4, 1e4 + 1e5})};
  const auto ts = shoot(s, slanted);
  ASSERT_TRUE(ts);
  EXPECT_NEAR(length(slanted.at(*ts) - s.center), 1, 1e-6);
}

TEST(SphereIntersect, AcceptsOnlyTheOpenInterval) {
  const Sphere s = sphereAt({0, 0, 0}, 1);
  const Ray r{{0, 0, 5}, {0, 0, -1}};
  EXPECT_FALSE(shoot(s, r, 0, 4));
  EXPECT_TRUE(shoot(s, r, 0, 4.0000001));
  // Starting on the surface going in: t = 0 is excluded, the far side is found.
  const auto t = shoot(s, Ray{{0, 0, 1}, {0, 0, -1}});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 2);
  EXPECT_FALSE(shoot(s, Ray{{0, 0, 0}, {0, 0, 0}}));  // zero direction
}

Sphere ellipsoid() {
  Sphere s = sphereAt({1, 2, 3}, 1);
  s.ellipsoid = true;
  const double l[3][3] = {{2, 0, 0}, {0, 0.5, 0}, {0, 0, 1}};
  const double inv[3][3] = {{0.5, 0, 0}, {0, 2, 0}, {0, 0, 1}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      s.linear[r][c] = l[r][c];
      s.inv[r][c] = inv[r][c];
    }
  return s;
}

TEST(EllipsoidIntersect, HitsTheStretchedSurface) {
  const Sphere e = ellipsoid();
  const auto tx = shoot(e, Ray{{11, 2, 3}, {-1, 0, 0}});
  ASSERT_TRUE(tx);
  EXPECT_DOUBLE_EQ(*tx, 8);  // semi-axis 2 along x
  const auto ty = shoot(e, Ray{{1, 12, 3}, {0, -1, 0}});
  ASSERT_TRUE(ty);
  EXPECT_DOUBLE_EQ(*ty, 9.5);                             // semi-axis 0.5 along y
  EXPECT_FALSE(shoot(e, Ray{{1, 2.6, 13}, {0, 0, -1}}));  // outside along y
  EXPECT_TRUE(shoot(e, Ray{{2.9, 2, 13}, {0, 0, -1}}));   // inside along x
}

TEST(EllipsoidShape, NormalBoundsAndProjection) {
  const Sphere e = ellipsoid();
  const Vec3 n = e.normalAt({3, 2, 3});
  EXPECT_NEAR(n.x, 1, 1e-12);
  const Vec3 top = e.normalAt({1, 2.5, 3});
  EXPECT_NEAR(top.y, 1, 1e-12);
  const Box b = e.bounds();
  EXPECT_DOUBLE_EQ(b.lo.x, -1);
  EXPECT_DOUBLE_EQ(b.hi.y, 2.5);
  EXPECT_DOUBLE_EQ(b.hi.z, 4);
  const Vec3 p = e.project({3.1, 2, 3});
  EXPECT_NEAR(p.x, 3, 1e-12);
  // A slanted normal is the gradient of the implicit function, not the radial direction.
  const Vec3 q = e.center + Sphere::apply(e.linear, normalize(Vec3{1, 1, 0}));
  const Vec3 g = e.normalAt(q);
  const Vec3 expected = normalize(Vec3{(q.x - 1) / 4, (q.y - 2) * 4, 0});
  EXPECT_NEAR(dot(g, expected), 1, 1e-12);
}

}  // namespace
}  // namespace raygrid
