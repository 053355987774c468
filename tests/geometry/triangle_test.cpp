// Möller–Trumbore triangle test: barycentrics, edges and vertices, parallel rays, back faces,
// the open interval (tmin, tmax), degenerate triangles and large coordinates.
#include <gtest/gtest.h>

#include <limits>

#include "raygrid/geometry/triangle.h"

namespace raygrid {
namespace {

const Triangle kTri = Triangle::fromVertices({0, 0, 0}, {2, 0, 0}, {0, 2, 0});

struct Result {
  bool hit;
  double t, u, v;
};
Result shoot(const Triangle& tri, const Ray& r, double tmin = 0, double tmax = kInfinity) {
  Result res{};
  res.hit = intersectTriangle(tri, r, tmin, tmax, res.t, res.u, res.v);
  return res;
}

TEST(TriangleIntersect, GivesTAndTheBarycentricsOfVertices1And2) {
  const Result r = shoot(kTri, Ray{{0.5, 0.25, 3}, {0, 0, -1}});
  ASSERT_TRUE(r.hit);
  EXPECT_DOUBLE_EQ(r.t, 3);
  EXPECT_DOUBLE_EQ(r.u, 0.25);
  EXPECT_DOUBLE_EQ(r.v, 0.125);
  const Vec3 p = kTri.p0 + kTri.e1 * r.u + kTri.e2 * r.v;
  EXPECT_DOUBLE_EQ(p.x, 0.5);
  EXPECT_DOUBLE_EQ(p.y, 0.25);
}

TEST(TriangleIntersect, TIsInTheRaysOwnParameterForUnnormalizedDirections) {
  const Result r = shoot(kTri, Ray{{0.5, 0.5, 3}, {0, 0, -4}});
  ASSERT_TRUE(r.hit);
  EXPECT_DOUBLE_EQ(r.t, 0.75);
}

TEST(TriangleIntersect, BackFacesAreHitToo) {
  const Result front = shoot(kTri, Ray{{0.5, 0.5, 1}, {0, 0, -1}});
  const Result back = shoot(kTri, Ray{{0.5, 0.5, -1}, {0, 0, 1}});
  ASSERT_TRUE(front.hit);
  ASSERT_TRUE(back.hit);
  EXPECT_DOUBLE_EQ(front.t, back.t);
  EXPECT_DOUBLE_EQ(front.u, back.u);
  EXPECT_DOUBLE_EQ(front.v, back.v);
}

TEST(TriangleIntersect, EdgesAndVerticesAreInclusive) {
  EXPECT_TRUE(shoot(kTri, Ray{{1, 0, 1}, {0, 0, -1}}).hit);  // edge v = 0
  EXPECT_TRUE(shoot(kTri, Ray{{0, 1, 1}, {0, 0, -1}}).hit);  // edge u = 0
  EXPECT_TRUE(shoot(kTri, Ray{{1, 1, 1}, {0, 0, -1}}).hit);  // edge u + v = 1
  EXPECT_TRUE(shoot(kTri, Ray{{0, 0, 1}, {0, 0, -1}}).hit);  // vertex 0
  const Result v2 = shoot(kTri, Ray{{0, 2, 1}, {0, 0, -1}});
  ASSERT_TRUE(v2.hit);
  EXPECT_EQ(v2.u, 0);
  EXPECT_EQ(v2.v, 1);
}

TEST(TriangleIntersect, MissesJustOutsideEachEdge) {
  const double e = 1e-12;
  EXPECT_FALSE(shoot(kTri, Ray{{1, -e, 1}, {0, 0, -1}}).hit);
  EXPECT_FALSE(shoot(kTri, Ray{{-e, 1, 1}, {0, 0, -1}}).hit);
  EXPECT_FALSE(shoot(kTri, Ray{{1 + e, 1 + e, 1}, {0, 0, -1}}).hit);
}

TEST(TriangleIntersect, SharedEdgeIsHitByAtLeastOneOfTheTwoTriangles) {
  const Triangle a = Triangle::fromVertices({0, 0, 0}, {1, 0, 0}, {0.3, 1, 0});
  const Triangle b = Triangle::fromVertices({1, 0, 0}, {1.3, 1, 0}, {0.3, 1, 0});
  for (int i = 1; i < 100; ++i) {
    const double s = i / 100.0;
    const Vec3 onEdge = Vec3{1, 0, 0} * (1 - s) + Vec3{0.3, 1, 0} * s;
    const Ray r{onEdge + Vec3{0.1, 0.2, 1}, Vec3{-0.1, -0.2, -1}};
    EXPECT_TRUE(shoot(a, r).hit || shoot(b, r).hit) << s;
  }
}

TEST(TriangleIntersect, RaysParallelToThePlaneMiss) {
  EXPECT_FALSE(shoot(kTri, Ray{{-1, 0.5, 0}, {1, 0, 0}}).hit);  // in the plane
  EXPECT_FALSE(shoot(kTri, Ray{{-1, 0.5, 1}, {1, 0, 0}}).hit);  // above it
}

TEST(TriangleIntersect, AcceptsOnlyTheOpenInterval) {
  const Ray r{{0.5, 0.5, 2}, {0, 0, -1}};
  EXPECT_FALSE(shoot(kTri, r, 0, 2).hit);  // t == tmax
  EXPECT_TRUE(shoot(kTri, r, 0, std::nextafter(2.0, 3.0)).hit);
  EXPECT_FALSE(shoot(kTri, r, 2, kInfinity).hit);                  // t == tmin
  EXPECT_FALSE(shoot(kTri, Ray{{0.5, 0.5, -2}, {0, 0, -1}}).hit);  // behind the origin
  EXPECT_FALSE(shoot(kTri, Ray{{0.5, 0.5, 0}, {0, 0, -1}}).hit);   // t == 0
}

TEST(TriangleIntersect, DegenerateTrianglesNeverHit) {
  const Triangle line = Triangle::fromVertices({0, 0, 0}, {1, 1, 0}, {2, 2, 0});
  const Triangle point = Triangle::fromVertices({1, 1, 1}, {1, 1, 1}, {1, 1, 1});
  EXPECT_FALSE(shoot(line, Ray{{1, 1, 1}, {0, 0, -1}}).hit);
  EXPECT_FALSE(shoot(point, Ray{{1, 1, 0}, {0, 0, 1}}).hit);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(shoot(Triangle::fromVertices({0, 0, 0}, {nan, 0, 0}, {0, 1, 0}), Ray{{0.1, 0.1, 1}, {0, 0, -1}}).hit);
}

TEST(TriangleIntersect, StaysAccurateFarFromTheOrigin) {
  const Vec3 o{1e5, -2e5, 4e4};
  const Triangle far = Triangle::fromVertices(o, o + Vec3{1, 0, 0}, o + Vec3{0, 1, 0});
  const Result r = shoot(far, Ray{o + Vec3{0.25, 0.5, 1e5}, {0, 0, -1}});
  ASSERT_TRUE(r.hit);
  EXPECT_NEAR(r.t, 1e5, 1e-9);
  EXPECT_NEAR(r.u, 0.25, 1e-9);
  EXPECT_NEAR(r.v, 0.5, 1e-9);
}

TEST(TriangleShape, NormalAndBounds) {
  EXPECT_EQ(kTri.faceNormal(), (Vec3{0, 0, 1}));
  const Box b = kTri.bounds();
  EXPECT_EQ(b.lo, (Vec3{0, 0, 0}));
  EXPECT_EQ(b.hi, (Vec3{2, 2, 0}));
  EXPECT_EQ(kTri.vertex(2), (Vec3{0, 2, 0}));
}

}  // namespace
}  // namespace raygrid
