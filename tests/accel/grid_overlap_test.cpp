// Triangle–box and sphere–box overlap tests: exact on clear cases, never wrong towards "miss".
#include <gtest/gtest.h>

#include "grid_test_scenes.h"
#include "raygrid/accel/grid_overlap.h"

namespace raygrid {
namespace {

bool overlaps(const Vec3& a, const Vec3& b, const Vec3& c, const Box& box) {
  return box.overlaps(Triangle::fromVertices(a, b, c).bounds()) &&
         triangleOverlapsBoxSat(a, b, c, box.center(), box.size() * 0.5);
}

TEST(TriangleBoxOverlap, ClearCases) {
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(overlaps({0.2, 0.2, 0.5}, {0.8, 0.2, 0.5}, {0.5, 0.8, 0.5}, unit));     // inside
  EXPECT_TRUE(overlaps({-5, -5, 0.5}, {5, -5, 0.5}, {0, 5, 0.5}, unit));              // box inside triangle
  EXPECT_TRUE(overlaps({0.5, 0.5, -1}, {0.5, 0.5, 2}, {3, 3, 0.5}, unit));            // piercing
  EXPECT_FALSE(overlaps({0.2, 0.2, 1.5}, {0.8, 0.2, 1.5}, {0.5, 0.8, 1.5}, unit));    // above
  // Bounding boxes overlap, but the triangle passes beside the box's corner: only the
  // triangle's normal or an edge axis separates them.
  EXPECT_FALSE(overlaps({2.6, -0.5, 0.5}, {-0.5, 2.6, 0.5}, {2.6, 2.6, 0.5}, unit));
  EXPECT_FALSE(overlaps({2, 0, 0}, {0, 2, 0}, {0, 0, 2.5}, Box{{-0.1, -0.1, -0.1}, {0.3, 0.3, 0.3}}));
  EXPECT_TRUE(overlaps({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, Box{{0.2, 0.2, 0.2}, {0.5, 0.5, 0.5}}));
}

TEST(TriangleBoxOverlap, TouchingCountsAsOverlapping) {
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(overlaps({1, 0.2, 0.2}, {2, 0.5, 0.2}, {1.5, 0.8, 0.8}, unit));  // one vertex on a face
  EXPECT_TRUE(overlaps({0, 0, 1}, {1, 0, 1}, {0, 1, 1}, unit));                // lying in a face
  EXPECT_TRUE(overlaps({3, 0, 0}, {0, 3, 0}, {0, 0, 3}, unit));  // the plane through a corner
  EXPECT_TRUE(overlaps({2.5, -0.5, 0.5}, {-0.5, 2.5, 0.5}, {2.6, 2.6, 0.5}, unit));  // an edge through a corner
}

TEST(TriangleBoxOverlap, DegenerateTrianglesAreSegmentsAndPoints) {
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(overlaps({-1, 0.5, 0.5}, {2, 0.5, 0.5}, {0.5, 0.5, 0.5}, unit));  // segment through
  // A segment whose bounding box overlaps the box but which passes beside its corner.
  EXPECT_FALSE(overlaps({1.6, -0.2, 0.5}, {-0.2, 1.6, 0.5}, {0.7, 0.7, 0.5}, Box{{0, 0, 0}, {0.6, 0.6, 1}}));
  EXPECT_TRUE(overlaps({0.5, 0.5, 0.5}, {0.5, 0.5, 0.5}, {0.5, 0.5, 0.5}, unit));  // point inside
}

// Points sampled on a triangle that fall in the box prove overlap; the SAT must agree.
TEST(TriangleBoxOverlap, NeverMissesASampledIntersection) {
  testing::Draw d(21);
  int provenOverlaps = 0, separated = 0;
  for (int i = 0; i < 4000; ++i) {
    const Box cube{{0, 0, 0}, {1, 1, 1}};
    const Vec3 centre = d.inBox(Box{{-0.5, -0.5, -0.5}, {1.5, 1.5, 1.5}});
    const double size = d.range(0.05, 2);
    const Vec3 a = centre + d.direction() * size, b = centre + d.direction() * size, c = centre + d.direction() * size;
    bool sampledInside = false;
    for (int k = 0; k < 200 && !sampledInside; ++k) {
      double u = d.uniform(), v = d.uniform();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      sampledInside = cube.contains(a + (b - a) * u + (c - a) * v);
    }
    const bool sat = overlaps(a, b, c, cube);
    if (sampledInside) {
      ++provenOverlaps;
      EXPECT_TRUE(sat) << i;
    }
    separated += !sat;
  }
  EXPECT_GT(provenOverlaps, 500);
  EXPECT_GT(separated, 500);
}

TEST(SphereBoxOverlap, DistanceToTheBox) {
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(sphereOverlapsBox({0.5, 0.5, 0.5}, 0.1, unit));
  EXPECT_TRUE(sphereOverlapsBox({0.5, 0.5, 0.5}, 10, unit));
  EXPECT_TRUE(sphereOverlapsBox({1.5, 0.5, 0.5}, 0.5, unit));  // touching a face
  EXPECT_FALSE(sphereOverlapsBox({1.5, 0.5, 0.5}, 0.49, unit));
  // Near a corner: the boxes overlap, the sphere does not reach the corner.
  EXPECT_FALSE(sphereOverlapsBox({1.3, 1.3, 1.3}, 0.5, unit));
  EXPECT_TRUE(sphereOverlapsBox({1.3, 1.3, 1.3}, 0.53, unit));
}

TEST(SphereBoxOverlap, EllipsoidBoundingRadiusContainsTheEllipsoid) {
  Sphere s;
  s.radius = 2;
  s.ellipsoid = true;
  const double l[3][3] = {{3, 0.5, 0}, {0, 0.2, 0}, {0.1, 0, 1}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.linear[r][c] = l[r][c];
  const double bound = boundingRadius(s);
  testing::Draw d(3);
  for (int i = 0; i < 1000; ++i) EXPECT_LE(length(Sphere::apply(s.linear, d.direction() * s.radius)), bound);
}

}  // namespace
}  // namespace raygrid
