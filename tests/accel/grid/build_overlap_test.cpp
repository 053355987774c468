// Triangle–box and sphere–box overlap tests: exact on clear cases, never wrong towards "miss".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "raygrid/accel/grid/build_overlap.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

bool overlaps(const Vec3& a, const Vec3& b, const Vec3& c, const Box& box) {
  return box.overlaps(Triangle::fromVertices(a, b, c).bounds()) &&
         triangleOverlapsBoxSat(a, b, c, box.center(), box.size() * 0.5);
}

TEST(TriangleBoxOverlap, ClearCases) {
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(overlaps({0.2, 0.2, 0.5}, {0.8, 0.2, 0.5}, {0.5, 0.8, 0.5}, unit));   // inside
  EXPECT_TRUE(overlaps({-5, -5, 0.5}, {5, -5, 0.5}, {0, 5, 0.5}, unit));            // box inside triangle
  EXPECT_TRUE(overlaps({0.5, 0.5, -1}, {0.5, 0.5, 2}, {3, 3, 0.5}, unit));          // piercing
  EXPECT_FALSE(overlaps({0.2, 0.2, 1.5}, {0.8, 0.2, 1.5}, {0.5, 0.8, 1.5}, unit));  // above
  // Bounding boxes overlap, but the triangle passes beside the box's corner: only the
  // triangle's normal or an edge axis separates them.
  EXPECT_FALSE(overlaps({2.6, -0.5, 0.5}, {-0.5, 2.6, 0.5}, {2.6, 2.6, 0.5}, unit));
  EXPECT_FALSE(overlaps({2, 0, 0}, {0, 2, 0}, {0, 0, 2.5}, Box{{-0.1, -0.1, -0.1}, {0.3, 0.3, 0.3}}));
  EXPECT_TRUE(overlaps({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, Box{{0.2, 0.2, 0.2}, {0.5, 0.5, 0.5}}));
}

TEST(TriangleBoxOverlap, TouchingCountsAsOverlapping) {
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(overlaps({1, 0.2, 0.2}, {2, 0.5, 0.2}, {1.5, 0.8, 0.8}, unit));        // one vertex on a face
  EXPECT_TRUE(overlaps({0, 0, 1}, {1, 0, 1}, {0, 1, 1}, unit));                      // lying in a face
  EXPECT_TRUE(overlaps({3, 0, 0}, {0, 3, 0}, {0, 0, 3}, unit));                      // the plane through a corner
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

// The test as it was before the edge axes could be skipped: all nine always tested.
bool satOnEveryAxis(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& centre, const Vec3& half) {
  const Vec3 v0 = a - centre, v1 = b - centre, v2 = c - centre;
  const Vec3 f[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Vec3 n = cross(f[0], f[1]);
  const double planeRadius = half.x * std::abs(n.x) + half.y * std::abs(n.y) + half.z * std::abs(n.z);
  if (std::abs(dot(n, v0)) > planeRadius) return false;
  for (const Vec3& fe : f)
    for (const Vec3& ax : {Vec3{0, -fe.z, fe.y}, Vec3{fe.z, 0, -fe.x}, Vec3{-fe.y, fe.x, 0}}) {
      const double p0 = dot(ax, v0), p1 = dot(ax, v1), p2 = dot(ax, v2);
      const double r = half.x * std::abs(ax.x) + half.y * std::abs(ax.y) + half.z * std::abs(ax.z);
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  return true;
}

// Skipping the edge axes when a vertex lies deep inside the box changes no answer: triangles with
// a vertex on, just inside and just outside a face or corner, slivers and points, at scales from
// 1e-120 to 1e120 (where the shortcut must stand aside), against boxes of unequal sides.
TEST(TriangleBoxOverlap, SkippingEdgeAxesForAVertexInsideChangesNoAnswer) {
  testing::Draw d(5);
  int skipped = 0, separatedByAnEdge = 0;
  for (int i = 0; i < 200000; ++i) {
    const double scale = std::pow(10.0, std::round(d.range(-12, 12)) * 10 * (i % 7 == 0));
    const Vec3 half = Vec3(d.range(0.1, 1), d.range(0.1, 1), d.range(0.1, 1)) * scale;
    const Vec3 centre = Vec3(d.range(-1, 1), d.range(-1, 1), d.range(-1, 1)) * (scale * d.range(0, 3));
    // The first vertex near a face, an edge or a corner of the box, on either side of it.
    Vec3 a;
    for (int k = 0; k < 3; ++k) {
      const double side = d.uniform() < 0.5 ? -1 : 1;
      const double t = d.uniform();
      const double at = t < 0.3 ? 1 - std::pow(10.0, -d.range(0, 15))
                                : (t < 0.6 ? 1 + std::pow(10.0, -d.range(0, 15)) : d.range(0, 1.2));
      a[k] = centre[k] + side * half[k] * at;
    }
    const double size = scale * std::pow(10.0, -d.range(0, 3));
    Vec3 b = a + d.direction() * size, c = a + d.direction() * size;
    if (i % 11 == 0) c = b + (b - a) * d.range(-2, 2);  // a sliver, or a segment
    if (i % 13 == 0) b = c = a;                         // a point
    const Vec3 f[3] = {b - a, c - b, a - c};
    const Vec3 v[3] = {a - centre, b - centre, c - centre};
    const bool full = satOnEveryAxis(a, b, c, centre, half);
    ASSERT_EQ(triangleOverlapsBoxSat(a, b, c, centre, half), full) << i;
    skipped += edgeAxesCannotSeparate(v, f, half);
    separatedByAnEdge += !full && std::abs(dot(cross(f[0], f[1]), v[0])) <= half.x * std::abs(cross(f[0], f[1]).x) +
                                                                                half.y * std::abs(cross(f[0], f[1]).y) +
                                                                                half.z * std::abs(cross(f[0], f[1]).z);
  }
  EXPECT_GT(skipped, 20000);           // the shortcut is taken
  EXPECT_GT(separatedByAnEdge, 2000);  // and the edge axes it skips do separate elsewhere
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
