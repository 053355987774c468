// Infinite plane intersection: both sides, parallel rays, the open interval, and the frame.
#include <gtest/gtest.h>

#include "raygrid/geometry/plane.h"

#include "shoot.h"

namespace raygrid {
namespace {

TEST(PlaneIntersect, HitsFromEitherSide) {
  const Plane p{{0, 1, 0}, {0, 1, 0}};
  const auto above = shoot(p, Ray{{3, 4, 5}, {0, -1, 0}});
  ASSERT_TRUE(above);
  EXPECT_DOUBLE_EQ(*above, 3);
  const auto below = shoot(p, Ray{{3, -1, 5}, {0, 2, 0}});
  ASSERT_TRUE(below);
  EXPECT_DOUBLE_EQ(*below, 1);
}

TEST(PlaneIntersect, ParallelAndReceding) {
  const Plane p{{0, 0, 0}, {0, 0, 1}};
  EXPECT_FALSE(shoot(p, Ray{{0, 0, 1}, {1, 0, 0}}));
  EXPECT_FALSE(shoot(p, Ray{{0, 0, 0}, {1, 0, 0}}));  // in the plane
  EXPECT_FALSE(shoot(p, Ray{{0, 0, 1}, {0, 0, 1}}));
}

TEST(PlaneIntersect, AcceptsOnlyTheOpenInterval) {
  const Plane p{{0, 0, 0}, {0, 0, 1}};
  const Ray r{{0, 0, 2}, {0, 0, -1}};
  EXPECT_FALSE(shoot(p, r, 0, 2));
  EXPECT_TRUE(shoot(p, r, 0, 2.0000001));
  EXPECT_FALSE(shoot(p, Ray{{0, 0, 0}, {0, 0, -1}}));  // t == 0
}

TEST(PlaneIntersect, SlantedPlaneFarAway) {
  const Plane p{{4e4, 0, 0}, normalize(Vec3{1, 1, 0})};
  const Ray r{{0, 0, 0}, {1, 0, 0}};
  const auto t = shoot(p, r);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 4e4, 1e-9);
}

TEST(PlaneFrame, IsOrthonormalAroundTheNormal) {
  for (const Vec3& n : {Vec3{0, 1, 0}, Vec3{0, 0, -1}, normalize(Vec3{1, 2, 3})}) {
    const Frame f = Plane{{0, 0, 0}, n}.frame();
    EXPECT_NEAR(dot(f.s, f.t), 0, 1e-12);
    EXPECT_NEAR(dot(f.s, n), 0, 1e-12);
    EXPECT_NEAR(length(f.s), 1, 1e-12);
    EXPECT_NEAR(length(f.t), 1, 1e-12);
  }
}

}  // namespace
}  // namespace raygrid
