// The AOVs: cells and tests equal what the grid did, on scenes whose counts are known by
// construction and pixel by pixel against World::intersect; normal, albedo and prim; the same
// image for any thread count; the colour map's ends and its use for counts.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "raygrid/math/random.h"
#include "raygrid/render/aov.h"
#include "raygrid/render/aov_heatmap.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/colour_map.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

void addTriangle(SceneDesc& d, Vec3 a, Vec3 b, Vec3 c, int material = -1) {
  TriangleDesc t;
  t.v[0].position = a;
  t.v[1].position = b;
  t.v[2].position = c;
  t.material = material;
  d.triangles.push_back(t);
}

// A triangle filling the square [x0, x0 + 0.2] × [y0, y0 + 0.2] of the xy-plane's footprint and
// spanning z from 0 to 1, so that every cell it sits in is a whole column of the grid.
void addCornerTriangle(SceneDesc& d, double x0, double y0) {
  addTriangle(d, {x0, y0, 0}, {x0 + 0.2, y0, 1}, {x0, y0 + 0.2, 1});
}

GridSettings fixedGrid(GridResolution res, double nestedLambda) {
  GridSettings g;
  g.resolution = res;
  g.nestedLambda = nestedLambda;
  return g;
}

// The one pixel of a 1×1 render, whose eye ray is exactly the camera's view direction.
Color onePixel(const World& world, Vec3 eye, Vec3 dir, Aov aov) {
  CameraDesc cam;
  cam.eye = eye;
  cam.dir = dir;
  cam.up = std::abs(dir.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
  cam.halfAngle = 0.3;
  RenderSettings s;
  s.width = s.height = 1;
  s.aov = aov;
  s.threads = 1;
  return renderImage(world, cam, s).pixels[0];
}

// Point (cx, cy, cz) in cell units of the grid's top level.
Vec3 inCells(const Grid& g, double cx, double cy, double cz) {
  const Box b = g.bounds();
  const GridResolution n = g.resolution();
  return {b.lo.x + cx * (b.hi.x - b.lo.x) / n.nx, b.lo.y + cy * (b.hi.y - b.lo.y) / n.ny,
          b.lo.z + cz * (b.hi.z - b.lo.z) / n.nz};
}

}  // namespace

// Eight cells in a row, each holding one triangle in a corner (alternately the upper and the
// lower one), so every cell is occupied (no leap) and its primitives' box lies off the row's
// axis: a ray along the axis steps through all eight cells and tests nothing.
TEST(AovCounts, RayAlongARowVisitsEveryCellOfTheRowAndTestsNothing) {
  for (double nested : {0.0, kNestedLambda}) {
    SceneDesc d;
    for (int i = 0; i < 8; ++i) {
      const double lo = i % 2 ? 0.0 : 0.8;
      addTriangle(d, {i + 0.1, lo, lo}, {i + 0.9, lo + 0.2, lo}, {i + 0.5, lo, lo + 0.2});
    }
    const World w = World::build(d, fixedGrid({8, 1, 1}, nested));
    ASSERT_TRUE(w.grid().outliers().empty());
    for (int i = 0; i < 8; ++i) ASSERT_EQ(w.grid().cell(i, 0, 0).size(), 1u) << i;
    const Vec3 eye = inCells(w.grid(), -1, 0.5, 0.5);
    EXPECT_EQ(onePixel(w, eye, {1, 0, 0}, Aov::Cells).x, 8.0) << nested;
    EXPECT_EQ(onePixel(w, eye, {1, 0, 0}, Aov::Tests).x, 0.0) << nested;
    // Backwards along the same row: the same cells.
    EXPECT_EQ(onePixel(w, inCells(w.grid(), 9, 0.5, 0.5), {-1, 0, 0}, Aov::Cells).x, 8.0) << nested;
  }
}

// A 5×5×1 grid, every cell occupied by a triangle in the corner away from the ray, and a ray
// from (0, 0.3) to (5, 4.7) in cell units: it crosses the 4 inner vertical and the 4 inner
// horizontal boundaries at distinct points, so it visits 2·5 − 1 = 9 cells, and tests nothing.
TEST(AovCounts, DiagonalRayVisitsOneCellPerBoundaryCrossedPlusOne) {
  constexpr int kN = 5;
  SceneDesc d;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      // The ray runs close to the diagonal: above it, it passes a cell's lower right corner;
      // below it, its upper left one; on it, through the middle.
      if (j >= i)
        addCornerTriangle(d, i + 0.05, j + 0.75);  // upper left
      else
        addCornerTriangle(d, i + 0.75, j + 0.05);  // lower right
    }
  const World w = World::build(d, fixedGrid({kN, kN, 1}, 0));
  ASSERT_TRUE(w.grid().outliers().empty());
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) ASSERT_EQ(w.grid().cell(i, j, 0).size(), 1u) << i << " " << j;
  const double slope = (kN - 0.6) / kN;
  const Vec3 eye = inCells(w.grid(), -1, 0.3 - slope, 0.5);
  const Vec3 dir = normalize(inCells(w.grid(), 1, 0.3 + slope, 0.5) - inCells(w.grid(), 0, 0.3, 0.5));
  EXPECT_EQ(onePixel(w, eye, dir, Aov::Cells).x, 2.0 * kN - 1);
  EXPECT_EQ(onePixel(w, eye, dir, Aov::Tests).x, 0.0);
}

// One top cell split into a nested grid: the top cell counts once and each nested cell the ray
// crosses once more. The triangles lie in a thin layer at the top, the ray runs along x through
// the middle of the box and meets none of them, so it crosses a whole row of nested cells.
TEST(AovCounts, NestedCellsAreCountedWithTheirTopCell) {
  SceneDesc d;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      addTriangle(d, {i * 0.1, j * 0.1, 0.95}, {i * 0.1 + 0.1, j * 0.1, 1}, {i * 0.1, j * 0.1 + 0.1, 1});
  addTriangle(d, {0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0.05});  // the box reaches down to z = 0
  const World w = World::build(d, fixedGrid({1, 1, 1}, 8));
  const GridResolution n = w.grid().nestedResolution(0, 0, 0);
  ASSERT_GT(n.nx, 1);
  ASSERT_GT(n.nz, 2);  // the middle row of nested cells is empty: nothing there to hit
  const Vec3 eye = inCells(w.grid(), -1, 0.5, 0.5);
  EXPECT_EQ(onePixel(w, eye, {1, 0, 0}, Aov::Cells).x, 1.0 + n.nx);
  EXPECT_EQ(onePixel(w, eye, {1, 0, 0}, Aov::Tests).x, 0.0);
}

// A one-cell grid: a ray that hits the nearest of its primitives has tested every primitive
// in the cell (the nearest hit could be any of them), and a plane besides.
TEST(AovCounts, RayHittingTheFirstTriangleOfAOneCellGridTestsTheCellsPrimitives) {
  SceneDesc d;
  for (int k = 0; k < 4; ++k) addTriangle(d, {-1, -1, -double(k)}, {1, -1, -double(k)}, {0, 1, -double(k)});
  d.spheres.push_back(SphereDesc{{3, 3, -2}, 0.5});
  d.spheres.push_back(SphereDesc{{-3, 3, -2}, 0.5});
  const World w = World::build(d, fixedGrid({1, 1, 1}, 0));
  ASSERT_TRUE(w.grid().outliers().empty());
  ASSERT_EQ(w.grid().cell(0, 0, 0).size(), 6u);
  const Vec3 eye{0, 0, 5}, dir{0, 0, -1};
  EXPECT_EQ(onePixel(w, eye, dir, Aov::Depth).x, 5.0);  // the first triangle
  EXPECT_EQ(onePixel(w, eye, dir, Aov::Tests).x, 6.0);
  EXPECT_EQ(onePixel(w, eye, dir, Aov::Cells).x, 1.0);

  d.planes.push_back(PlaneDesc{{0, 0, -10}, {0, 0, 1}});
  const World withPlane = World::build(d, fixedGrid({1, 1, 1}, 0));
  EXPECT_EQ(onePixel(withPlane, eye, dir, Aov::Tests).x, 7.0);
}

// A leaf holds an even number of triangles (an odd run repeats its last one, tested in the
// second lane of the pair test): that test really runs, and is counted.
TEST(AovCounts, TheLeafsPaddingTriangleIsCountedAsTheTestItIs) {
  SceneDesc d;
  for (int k = 0; k < 5; ++k) addTriangle(d, {-1, -1, -double(k)}, {1, -1, -double(k)}, {0, 1, -double(k)});
  const World w = World::build(d, fixedGrid({1, 1, 1}, 0));
  ASSERT_EQ(w.grid().cell(0, 0, 0).size(), 5u);
  EXPECT_EQ(onePixel(w, {0, 0, 5}, {0, 0, -1}, Aov::Tests).x, 6.0);
}

namespace {

// A few hundred triangles and spheres in a box, under the automatic (two-level) grid.
SceneDesc clutter() {
  SceneDesc d;
  std::uint64_t k = 1;
  auto next = [&k] { return double((k = mix64(k)) >> 11) * 0x1.0p-53; };
  for (int i = 0; i < 600; ++i) {
    const Vec3 c{next() * 4 - 2, next() * 4 - 2, next() * 4 - 2};
    addTriangle(d, c, c + Vec3{next() * 0.4, next() * 0.1, 0}, c + Vec3{0, next() * 0.4, next() * 0.2});
  }
  for (int i = 0; i < 40; ++i) d.spheres.push_back(SphereDesc{{next() * 4 - 2, next() * 4 - 2, next() * 4 - 2}, 0.1});
  d.planes.push_back(PlaneDesc{{0, -3, 0}, {0, 1, 0}});
  return d;
}

const CameraDesc kClutterCam = lookAt({1, 2, 7}, {0, 0, 0}, 0.45);

}  // namespace

TEST(AovCounts, EveryPixelHoldsWhatIntersectCountedForItsCentreRay) {
  const World w = World::build(clutter());
  RenderSettings s;
  s.width = 48;
  s.height = 40;
  s.threads = 2;
  const Camera camera(kClutterCam, s.width, s.height);
  s.aov = Aov::Cells;
  const Image cells = renderImage(w, kClutterCam, s);
  s.aov = Aov::Tests;
  const Image tests = renderImage(w, kClutterCam, s);
  double total = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      TraversalStats counted;
      (void)w.intersect(camera.ray(x + 0.5, y + 0.5), kInfinity, &counted);
      ASSERT_EQ(cells.at(x, y).x, double(counted.cellsVisited)) << x << " " << y;
      ASSERT_EQ(tests.at(x, y).x, double(counted.primTests)) << x << " " << y;
      ASSERT_EQ(cells.at(x, y).y, cells.at(x, y).x);
      total += double(counted.cellsVisited);
    }
  EXPECT_GT(total, 3.0 * s.width * s.height);  // the scene makes the walk work
}

TEST(AovCounts, TheRendersStatisticsSumThePixels) {
  const World w = World::build(clutter());
  RenderSettings s;
  s.width = 32;
  s.height = 24;
  s.aov = Aov::Tests;
  Renderer r(w, s);
  r.render(Camera(kClutterCam, s.width, s.height));
  const AovRange range = aovRange(r.snapshot());
  EXPECT_EQ(r.stats().traversal.primTests, std::uint64_t(std::llround(range.mean * double(range.pixels))));
  EXPECT_EQ(r.stats().rays[int(RayKind::Eye)], std::uint64_t(s.width * s.height));
  EXPECT_EQ(r.stats().totalRays(), std::uint64_t(s.width * s.height));
}

TEST(Aov, EveryAovIsTheSameForOneTwoAndFourThreads) {
  const World w = World::build(clutter());
  for (Aov aov : {Aov::Depth, Aov::Cells, Aov::Tests, Aov::Normal, Aov::Albedo, Aov::Prim}) {
    RenderSettings s;
    s.width = 40;
    s.height = 36;
    s.aov = aov;
    s.threads = 1;
    const Image one = renderImage(w, kClutterCam, s);
    for (int threads : {2, 4}) {
      s.threads = threads;
      const Image many = renderImage(w, kClutterCam, s);
      ASSERT_EQ(many.pixels.size(), one.pixels.size());
      for (std::size_t i = 0; i < one.pixels.size(); ++i) {
        // Bit for bit (NaN never occurs; +inf for a missed depth compares equal).
        ASSERT_EQ(many.pixels[i].x, one.pixels[i].x) << aovName(aov) << " " << threads << " " << i;
        ASSERT_EQ(many.pixels[i].y, one.pixels[i].y);
        ASSERT_EQ(many.pixels[i].z, one.pixels[i].z);
      }
    }
  }
}

TEST(Aov, NormalFacesTheRayAndAlbedoIsDiffuseTimesTexture) {
  SceneDesc d;
  MaterialDesc m = diffuseOnly({0.5, 0.4, 0.8});
  m.texture = 0;
  d.materials.push_back(m);
  d.textures.push_back(TextureDesc{"", Image(1, 1, Color{0.5, 1.0, 0.25})});
  // A quad in the plane z = 0 whose own normal points away from the camera (clockwise as seen).
  addQuad(d, {-1, -1, 0}, {-1, 1, 0}, {1, 1, 0}, {1, -1, 0}, 0);
  const World w = World::build(d);
  const Color n = onePixel(w, {0.2, 0.1, 3}, {0, 0, -1}, Aov::Normal);
  EXPECT_NEAR(n.x, 0, 1e-12);
  EXPECT_NEAR(n.y, 0, 1e-12);
  EXPECT_NEAR(n.z, 1, 1e-12);
  const Color a = onePixel(w, {0.2, 0.1, 3}, {0, 0, -1}, Aov::Albedo);
  EXPECT_DOUBLE_EQ(a.x, 0.25);
  EXPECT_DOUBLE_EQ(a.y, 0.4);
  EXPECT_DOUBLE_EQ(a.z, 0.2);
  // A miss: zero normal and albedo.
  EXPECT_EQ(onePixel(w, {5, 5, 3}, {0, 0, -1}, Aov::Normal).z, 0.0);
  EXPECT_EQ(onePixel(w, {5, 5, 3}, {0, 0, -1}, Aov::Albedo).x, 0.0);
}

TEST(Aov, PrimGivesEachPrimitiveItsOwnColourAndAMissBlack) {
  SceneDesc d;
  addQuad(d, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, -1);  // two triangles along the diagonal
  const World w = World::build(d);
  const Color lower = onePixel(w, {0.5, -0.5, 3}, {0, 0, -1}, Aov::Prim);
  const Color upper = onePixel(w, {-0.5, 0.5, 3}, {0, 0, -1}, Aov::Prim);
  EXPECT_EQ(lower, primitiveColour({PrimKind::Triangle, 0}));
  EXPECT_EQ(upper, primitiveColour({PrimKind::Triangle, 1}));
  EXPECT_EQ(onePixel(w, {5, 5, 3}, {0, 0, -1}, Aov::Prim), Color(0.0));
  // Neighbouring indices get distinguishable colours, none of them black.
  std::set<std::tuple<int, int, int>> seen;
  for (std::uint32_t i = 0; i < 64; ++i) {
    const Color c = primitiveColour({PrimKind::Triangle, i});
    EXPECT_GE(std::min({c.x, c.y, c.z}), 0.2);
    seen.insert({int(c.x * 255), int(c.y * 255), int(c.z * 255)});
  }
  EXPECT_EQ(seen.size(), 64u);
  EXPECT_NE(primitiveColour({PrimKind::Triangle, 3}), primitiveColour({PrimKind::Sphere, 3}));
}

TEST(Aov, NamesParseBackToTheirAov) {
  for (std::string_view name : aovNames()) EXPECT_EQ(aovName(parseAov(name).value()), name);
  EXPECT_EQ(parseAov("cells"), Aov::Cells);
  EXPECT_FALSE(parseAov("cell").has_value());
}

namespace {
int byte(double v) { return int(std::lround(v * 255)); }
}  // namespace

// Viridis's published ends and middle (#440154, #21918C, #FDE725), which the fit meets within
// 4/255; and its lightness rises all the way, which is what makes it readable as a scale.
TEST(ColourMap, ViridisRunsFromItsPublishedDarkEndToItsBrightEnd) {
  const Color lo = viridis(0), mid = viridis(0.5), hi = viridis(1);
  const int expected[3][3] = {{0x44, 0x01, 0x54}, {0x21, 0x91, 0x8C}, {0xFD, 0xE7, 0x25}};
  const Color got[3] = {lo, mid, hi};
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(byte(got[i].x) - expected[i][0]), 4) << i;
    EXPECT_LE(std::abs(byte(got[i].y) - expected[i][1]), 4) << i;
    EXPECT_LE(std::abs(byte(got[i].z) - expected[i][2]), 4) << i;
  }
  double previous = -1;
  for (int i = 0; i <= 255; ++i) {
    const Color c = viridis(i / 255.0);
    const double luma = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
    EXPECT_GT(luma, previous) << i;
    previous = luma;
  }
  EXPECT_EQ(viridis(-3), lo);
  EXPECT_EQ(viridis(7), hi);
  EXPECT_EQ(viridis(std::nan("")), lo);
}

TEST(ColourMap, CountsMapFromZeroToTheTop) {
  Image counts(4, 1);
  counts.pixels = {Color(0.0), Color(5.0), Color(10.0), Color(25.0)};
  const AovRange r = aovRange(counts);
  EXPECT_EQ(r.min, 0);
  EXPECT_EQ(r.max, 25);
  EXPECT_EQ(r.mean, 10);
  EXPECT_EQ(heatmapTop(r, 0), 25);
  EXPECT_EQ(heatmapTop(r, 10), 10);
  const Image shown = aovDisplayImage(counts, Aov::Cells, 10);
  EXPECT_EQ(shown.pixels[0], viridis(0));
  EXPECT_EQ(shown.pixels[1], viridis(0.5));
  EXPECT_EQ(shown.pixels[2], viridis(1));
  EXPECT_EQ(shown.pixels[3], viridis(1));  // above the top: the top colour
  // Only the rendered pixels (weight > 0) count towards the range.
  Image weights(4, 1, Color(1.0));
  weights.pixels[0] = Color(0.0);
  EXPECT_EQ(aovRange(counts, &weights).min, 5);
  EXPECT_EQ(aovRange(counts, &weights).pixels, 3u);
}
