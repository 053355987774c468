// The binner's fast path (the sieve, row by row) against the exact test on every cell of the
// triangle's box: the same cells, at both levels' kinds of grid and far from the origin; and its
// primitives' boxes against Triangle::bounds() and Sphere::bounds().
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "raygrid/accel/grid/build_binner.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

std::vector<std::size_t> cellsOf(const Binner& binner, const Triangle& t, bool exact) {
  std::vector<std::size_t> cells;
  auto emit = [&](std::size_t c) { cells.push_back(c); };
  if (exact)
    binner.triangleByExactTests(t, emit);
  else
    binner.triangle(t, emit);
  std::sort(cells.begin(), cells.end());
  return cells;
}

// Triangles of every kind the scenes hold: small and large, long slivers, edges along the grid
// axes, in planes of the grid, degenerate ones, and ones touching cell boundaries.
Triangle drawTriangle(testing::Draw& d, const Box& box) {
  const Vec3 size = box.size();
  const Vec3 a = d.inBox(box);
  const double extent = maxComponent(size) * d.range(0.001, 0.8);
  Vec3 b = a + d.direction() * extent, c = a + d.direction() * extent;
  switch (int(d.range(0, 6))) {
    case 0:
      c = a + (b - a) * d.range(0.2, 0.8) + d.direction() * (extent * 1e-3);
      break;  // sliver
    case 1:
      b = {a.x, a.y, a.z + extent};
      break;  // edge along z
    case 2:
      b.y = a.y, c.y = a.y;
      break;  // in a y plane
    case 3:
      c = a + (b - a) * 0.5;
      break;   // a segment
    case 4: {  // vertices on cell boundaries
      const Vec3 cell = size * (1.0 / 8);
      auto snap = [&](Vec3 p) {
        for (int k = 0; k < 3; ++k) p[k] = box.lo[k] + std::round((p[k] - box.lo[k]) / cell[k]) * cell[k];
        return p;
      };
      b = snap(b);
      c = snap(c);
      break;
    }
    default:
      break;
  }
  return Triangle::fromVertices(a, b, c);
}

TEST(GridBinner, SievedRowsGiveTheCellsOfTheExactTest) {
  testing::Draw d(77);
  const Vec3 offsets[] = {{0, 0, 0}, {-3, 2, 5}, {1e4, -2e4, 3e3}};
  const GridResolution resolutions[] = {{8, 8, 8}, {32, 5, 17}, {1, 30, 30}, {3, 3, 3}};
  std::size_t cellsSeen = 0, sieved = 0;
  for (const Vec3& offset : offsets)
    for (const GridResolution& res : resolutions) {
      const Box bounds{offset + Vec3(-1, -0.5, -2), offset + Vec3(1.5, 1, 1)};
      const Binner top(bounds, res);
      // A nested grid of one cell of a 4³ grid, as build_nested.cpp sets it up.
      const Vec3 cell = bounds.size() * 0.25, inv{4 / bounds.size().x, 4 / bounds.size().y, 4 / bounds.size().z};
      const std::uint8_t n[3] = {std::uint8_t(res.nx), std::uint8_t(res.ny), std::uint8_t(res.nz)};
      const Binner nested(bounds.lo + cell, cell, inv, n, top.magnitude());
      for (int i = 0; i < 400; ++i) {
        const Triangle t = drawTriangle(d, bounds);
        for (const Binner* binner : {&top, &nested}) {
          const std::vector<std::size_t> exact = cellsOf(*binner, t, true);
          ASSERT_EQ(cellsOf(*binner, t, false), exact) << "triangle " << i << " offset " << offset.x;
          cellsSeen += exact.size();
          sieved += binner->boxCells(t.bounds()) > 2;
        }
      }
    }
  EXPECT_GT(sieved, 5000u);
  EXPECT_GT(cellsSeen, 50000u);
}

// The build's boxes stand in for Triangle::bounds() and Sphere::bounds(): the same bits for every
// primitive, the awkward ones too (a NaN coordinate, which Box::extend() passes over, infinities,
// signed zeros, the far and the tiny), or the grid's cell boxes and cells would change.
class AwkwardValues {
 public:
  explicit AwkwardValues(std::uint64_t seed) : m_draw(seed) {}
  double next() {
    static constexpr double kAwkward[] = {
        std::numeric_limits<double>::quiet_NaN(), kInfinity, -kInfinity, 0.0, -0.0, 1e300, -1e-300, 5e-324};
    if (m_draw.uniform() < 0.1) return kAwkward[int(m_draw.range(0, 8))];
    return m_draw.range(-1, 1) * std::pow(10.0, m_draw.range(-20, 20));
  }
  testing::Draw& draw() { return m_draw; }

 private:
  testing::Draw m_draw;
};

::testing::AssertionResult sameBits(const Box& got, const Box& want) {
  const double g[6] = {got.lo.x, got.lo.y, got.lo.z, got.hi.x, got.hi.y, got.hi.z};
  const double w[6] = {want.lo.x, want.lo.y, want.lo.z, want.hi.x, want.hi.y, want.hi.z};
  for (int k = 0; k < 6; ++k)
    if (std::bit_cast<std::uint64_t>(g[k]) != std::bit_cast<std::uint64_t>(w[k]))
      return ::testing::AssertionFailure() << "bound " << k << ": " << g[k] << " instead of " << w[k];
  return ::testing::AssertionSuccess();
}

TEST(GridBinner, TriangleBoxIsTheTrianglesBoundsBitForBit) {
  AwkwardValues values(5);
  int nanVertices = 0;
  for (int i = 0; i < 20000; ++i) {
    const Triangle t{{values.next(), values.next(), values.next()},
                     {values.next(), values.next(), values.next()},
                     {values.next(), values.next(), values.next()}};
    nanVertices += std::isnan(t.p0.x) || std::isnan(t.e1.y) || std::isnan(t.e2.z);
    ASSERT_TRUE(sameBits(triangleBox(t), t.bounds())) << "triangle " << i;
  }
  EXPECT_GT(nanVertices, 100);
}

// Round spheres at awkward centres and radii (NaN, infinite, negative, zero), ellipsoids, cones.
TEST(GridBinner, SphereBoxIsTheSpheresBoundsBitForBit) {
  AwkwardValues values(6);
  int nanSpheres = 0;
  for (int i = 0; i < 20000; ++i) {
    Sphere s;
    s.center = {values.next(), values.next(), values.next()};
    s.radius = values.next();
    if (i % 10 == 1) s.ellipsoid = true, s.linear[0][1] = 0.5;
    if (i % 10 == 2)
      s.setCone(Cone{values.draw().inBox({{0, 0, 0}, {1, 1, 1}}), values.draw().direction(), 0.5, 0.2, 0.1});
    nanSpheres += std::isnan(s.center.z) || std::isnan(s.radius);
    ASSERT_TRUE(sameBits(sphereBox(s), s.bounds())) << "sphere " << i;
  }
  EXPECT_GT(nanSpheres, 100);
}

// BoxUnion, the unsplit cells' boxes, against Box::extend() over the same boxes: awkward ones,
// empty ones and NaN-free ones alike.
TEST(GridBinner, BoxUnionIsBoxExtendBitForBit) {
  AwkwardValues values(7);
  for (int i = 0; i < 2000; ++i) {
    Box want;
    BoxUnion got;
    for (int k = 0; k < 1 + i % 7; ++k) {
      const Box b = k % 3 == 2 ? Box{}
                               : Box{{values.next(), values.next(), values.next()},
                                     {values.next(), values.next(), values.next()}};
      want.extend(b);
      got.extend(b);
    }
    ASSERT_TRUE(sameBits(got.box(), want)) << "union " << i;
  }
}

}  // namespace
}  // namespace raygrid
