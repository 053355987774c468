// Grid unit tests: resolution text, the automatic rule, memory refusal, degenerate scenes,
// mailboxing, early termination, empty-space leaps, nesting, statistics and occupancy.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include "raygrid/accel/grid/build_binner.h"
#include "raygrid/accel/grid/build_cell_bounds.h"
#include "raygrid/accel/grid/build_nested.h"
#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/grid/leaf_blocks.h"
#include "raygrid/accel/grid/leaf_pairs.h"
#include "raygrid/accel/world.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

TEST(GridResolution, ParsesTheThreeForms) {
  EXPECT_TRUE(GridResolution::parse("auto").isAuto());
  EXPECT_EQ(GridResolution::parse("8"), (GridResolution{8, 8, 8}));
  EXPECT_EQ(GridResolution::parse("7x3x11"), (GridResolution{7, 3, 11}));
  EXPECT_EQ(GridResolution::parse("7x3x11").str(), "7x3x11");
  EXPECT_EQ(GridResolution{}.str(), "auto");
  EXPECT_EQ(GridResolution::parse(GridResolution{5, 6, 7}.str()), (GridResolution{5, 6, 7}));
}

TEST(GridResolution, RejectsMalformedTextWithTheTextInTheMessage) {
  for (const char* bad : {"", "0", "-3", "3x4", "3x4x", "x4x5", "axbxc", "3x4x5x6", "1e3", " 3", "3 ", "4x0x4",
                          "99999999999", "Auto", "3X4X5", "2.5"}) {
    try {
      (void)GridResolution::parse(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      if (*bad) {
        EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
      }
    }
  }
}

TEST(GridAutoResolution, SpreadsAboutLambdaNCellsOverTheBoxAspect) {
  const Box cube{{0, 0, 0}, {1, 1, 1}};
  const GridResolution r = autoResolution(cube, 1000, 4.0);
  EXPECT_EQ(r.nx, r.ny);
  EXPECT_EQ(r.ny, r.nz);
  EXPECT_NEAR(double(r.nx) * r.ny * r.nz, 4000, 4000 * 0.3);

  const Box slab{{0, 0, 0}, {4, 1, 2}};
  const GridResolution s = autoResolution(slab, 1000, 4.0);
  EXPECT_NEAR(double(s.nx) / s.ny, 4, 0.5);
  EXPECT_NEAR(double(s.nz) / s.ny, 2, 0.5);
}

TEST(GridAutoResolution, GivesAFlatBoxOneCellAcrossAndTheCountToTheOtherAxes) {
  const Box quad = cushionedBounds(Box{{0, 0, 0}, {1, 0, 1}});
  const GridResolution r = autoResolution(quad, 1000, 4.0);
  EXPECT_EQ(r.ny, 1);
  EXPECT_NEAR(double(r.nx) * r.nz, 4000, 4000 * 0.2);
  const Box line = cushionedBounds(Box{{0, 0, 0}, {0, 0, 10}});
  const GridResolution l = autoResolution(line, 100, 4.0);
  EXPECT_EQ(l.nx, 1);
  EXPECT_EQ(l.ny, 1);
  EXPECT_EQ(l.nz, 400);
}

TEST(GridAutoResolution, ClampsEveryAxis) {
  const GridResolution r = autoResolution(Box{{0, 0, 0}, {1, 1, 1}}, 1'000'000'000, 8.0, 100);
  EXPECT_EQ(r, (GridResolution{100, 100, 100}));
  EXPECT_EQ(autoResolution(Box{}, 10, 4.0), (GridResolution{1, 1, 1}));
  EXPECT_EQ(autoResolution(Box{{0, 0, 0}, {1, 1, 1}}, 0, 4.0), (GridResolution{1, 1, 1}));
}

TEST(GridAutoResolution, FineTopLevelUntilItsCellBudgetThenNeverBelowTheMinimum) {
  EXPECT_EQ(autoLambda(1), kMaxAutoLambda);
  EXPECT_EQ(autoLambda(std::size_t(kAutoTopCells / kMaxAutoLambda)), kMaxAutoLambda);
  // Between the two: the budget, kAutoTopCells cells in all.
  const std::size_t mid = std::size_t(kAutoTopCells / 2.5);
  EXPECT_GT(autoLambda(mid), kMinAutoLambda);
  EXPECT_LT(autoLambda(mid), kMaxAutoLambda);
  EXPECT_NEAR(autoLambda(mid) * double(mid), kAutoTopCells, 1.0);
  EXPECT_EQ(autoLambda(std::size_t(kAutoTopCells)), kMinAutoLambda);
  EXPECT_EQ(autoLambda(std::size_t(10 * kAutoTopCells)), kMinAutoLambda);
  // The densities are ordered, or the rule means nothing.
  for (std::size_t n = 1; n < std::size_t(4 * kAutoTopCells); n = n * 3 + 1)
    EXPECT_GE(autoLambda(n), autoLambda(3 * n + 1)) << n;
}

TEST(GridAutoResolution, TheBuiltTopLevelFollowsAutoLambda) {
  // 5000 small triangles in a cube: about autoLambda(5000)·5000 cubic cells, outliers none.
  const auto scene = testing::randomTriangles(5000, 0.01, 3);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{});
  EXPECT_TRUE(grid.outliers().empty());
  const double target = autoLambda(5000) * 5000;
  EXPECT_NEAR(double(grid.cellCount()), target, 0.3 * target);
  GridSettings one;
  one.lambda = 1;
  Grid coarse;
  coarse.build(scene.triangles, scene.spheres, one);
  EXPECT_NEAR(double(coarse.cellCount()), 5000, 0.3 * 5000);
}

TEST(GridBounds, CushionGrowsEveryAxisIncludingFlatOnes) {
  const Box b = cushionedBounds(Box{{0, 2, 0}, {10, 2, 10}});
  EXPECT_LT(b.lo.y, 2);
  EXPECT_GT(b.hi.y, 2);
  EXPECT_LT(b.lo.x, 0);
  EXPECT_LT(b.hi.x - 10, 1e-3);
  const Box point = cushionedBounds(Box{{0, 0, 0}, {0, 0, 0}});
  EXPECT_GT(minComponent(point.size()), 0);
  const Box far = cushionedBounds(Box{{1e5, 1e5, 1e5}, {1e5, 1e5, 1e5}});
  EXPECT_GT(minComponent(far.size()), 0);
}

TEST(GridMemory, RefusesAResolutionOverTheLimitNamingItAndTheNumbers) {
  const auto scene = testing::randomTriangles(100, 0.05, 1);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{{4, 4, 4}});
  const GridResolution before = grid.resolution();
  try {
    grid.build(scene.triangles, scene.spheres, GridSettings{{2000, 2000, 2000}, std::size_t(1) << 30});
    ADD_FAILURE() << "a 32 GB grid was accepted";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2000x2000x2000"), std::string::npos) << m;
    EXPECT_NE(m.find("1024.0 MiB"), std::string::npos) << m;
    EXPECT_NE(m.find("limit"), std::string::npos) << m;
  }
  // A refused build leaves the previous grid in place and usable.
  EXPECT_EQ(grid.resolution(), before);
  EXPECT_EQ(grid.cellCount(), 64u);
}

TEST(GridMemory, CountsReferencesTowardsTheLimit) {
  // A quad filling a 100x100x1 grid: the 240 kB of top-cell distances and records fit under
  // 250 kB, the leaves (offsets and two references per cell) on top do not.
  const std::vector<Triangle> tris{Triangle::fromVertices({0, 0, 0}, {1, 0, 0}, {0, 1, 0}),
                                   Triangle::fromVertices({1, 1, 0}, {1, 0, 0}, {0, 1, 0})};
  Grid grid;
  EXPECT_THROW(grid.build(tris, {}, GridSettings{{100, 100, 1}, 250'000}), std::runtime_error);
  grid.build(tris, {}, GridSettings{{100, 100, 1}, 400'000});
  EXPECT_LE(grid.memoryBytes(), 400'000u);
  const GridStats s = grid.occupancy();
  EXPECT_EQ(s.leafCells, 10'000u);  // two references a cell: none is crowded enough to nest
  EXPECT_EQ(grid.memoryBytes(), twoLevelMemoryBytes(grid.cellCount(), s.leafCells, s.leafRefs));
}

TEST(GridMemory, FallsBackToTheFlatGridWhenTheNestedLeavesDoNotFit) {
  // Big triangles in a 2x2x2 grid: every top cell is crowded, and its nested cells take several
  // times its references, so a limit between the flat and the nested grid's needs gives the flat
  // grid (the nested level stops binning once its references alone pass the limit), cell for
  // cell the grid asked for flat; one at the nested grid's need gives the nested grid.
  const testing::GeneratedScene scene = testing::randomTriangles(400, 0.4, 5);
  GridSettings flatSettings{{2, 2, 2}};
  flatSettings.nestedLambda = 0;
  Grid flat, nested;
  flat.build(scene.triangles, {}, flatSettings);
  nested.build(scene.triangles, {}, GridSettings{{2, 2, 2}});
  // What each level needs without the blocks, which take what the limit leaves (at most two
  // words a leaf more: none of these leaves is blocked at the flat grid's need).
  auto need = [](const Grid& g) {
    const GridStats s = g.occupancy();
    return twoLevelMemoryBytes(g.cellCount(), s.leafCells, s.leafRefs);
  };
  ASSERT_EQ(nested.occupancy().nestedGrids, 8u);
  ASSERT_GT(need(nested), 2 * need(flat) + 2 * 4 * nested.occupancy().leafCells);
  Grid limited;
  limited.build(scene.triangles, {}, GridSettings{{2, 2, 2}, (need(flat) + need(nested)) / 2});
  EXPECT_EQ(limited.occupancy().nestedGrids, 0u);
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) EXPECT_EQ(limited.cell(x, y, z), flat.cell(x, y, z));
  // At the nested grid's need (and room for its blocks' words) it is the nested grid.
  limited.build(scene.triangles, {}, GridSettings{{2, 2, 2}, need(nested) + 2 * 4 * nested.occupancy().leafCells});
  EXPECT_EQ(limited.occupancy().nestedGrids, 8u);
}

TEST(GridMemory, FillsTheSameCellsWhenTheCountPassCannotLogThem) {
  // Four big diagonal triangles in a 32³ grid: their bounding boxes cover all 32768 cells each,
  // the separating axes leave a few thousand. The count pass logs each primitive's cells for the
  // fill pass, beside the references; at this limit the references fit (6272) but the log
  // beside them (12544) does not, so the fill pass bins again, and must fill the same cells.
  const std::vector<Triangle> tris{Triangle::fromVertices({0, 0, 0}, {1, 1, 0}, {0.5, 0.5, 1}),
                                   Triangle::fromVertices({1, 0, 0}, {0, 1, 0}, {0.5, 0.5, 1}),
                                   Triangle::fromVertices({0, 0, 1}, {1, 1, 1}, {0.5, 0.5, 0}),
                                   Triangle::fromVertices({1, 0, 1}, {0, 1, 1}, {0.5, 0.5, 0})};
  const GridResolution res{32, 32, 32};
  const std::size_t limit = twoLevelMemoryBytes(32768, 32768, 0) + 4 * 10'000;  // room for 10000 references
  Grid logged, binnedTwice;
  logged.build(tris, {}, GridSettings{res});
  binnedTwice.build(tris, {}, GridSettings{res, limit});
  ASSERT_GT(logged.occupancy().totalRefs, 5'000u);
  EXPECT_EQ(binnedTwice.occupancy().totalRefs, logged.occupancy().totalRefs);
  for (int z = 0; z < res.nz; ++z)
    for (int y = 0; y < res.ny; ++y)
      for (int x = 0; x < res.nx; ++x)
        ASSERT_EQ(binnedTwice.cell(x, y, z), logged.cell(x, y, z)) << x << " " << y << " " << z;
}

TEST(GridMemory, AutoLowersItsResolutionInsteadOfRefusing) {
  // 64 KiB: the cells of the first λ fit in half of it, their references do not (an explicit
  // resolution of that size is refused); auto halves λ again until the whole grid fits.
  const auto scene = testing::randomTriangles(5000, 0.01, 2);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{{}, 64 * 1024});
  EXPECT_LE(grid.memoryBytes(), 64u * 1024);
  const GridResolution chosen = grid.resolution();
  GridSettings first{{}, std::size_t(1) << 30};
  first.lambda = autoLambda(5000) / 16;  // the first λ whose cells (24 bytes each) fit in 32 KiB
  Grid unlimited;
  unlimited.build(scene.triangles, scene.spheres, first);
  EXPECT_GT(unlimited.memoryBytes(), 64u * 1024);
  EXPECT_THROW(grid.build(scene.triangles, scene.spheres, GridSettings{unlimited.resolution(), 64 * 1024}),
               std::runtime_error);
  EXPECT_LT(std::size_t(chosen.nx) * chosen.ny * chosen.nz, unlimited.cellCount());
}

TEST(GridMemory, WorldBuildAndRebuildReportRefusalAndKeepTheOldGrid) {
  SceneDesc desc;
  TriangleDesc td;
  td.v[1].position = {1, 0, 0};
  td.v[2].position = {0, 1, 0};
  desc.triangles.push_back(td);
  EXPECT_THROW((void)World::build(desc, GridSettings{{5000, 5000, 5000}}), std::runtime_error);
  World w = World::build(desc, GridSettings{{3, 3, 3}});
  EXPECT_THROW(w.rebuildGrid(GridSettings{{5000, 5000, 5000}}), std::runtime_error);
  EXPECT_EQ(w.grid().resolution(), (GridResolution{3, 3, 3}));
  EXPECT_TRUE(w.intersect(Ray{{0.2, 0.2, 1}, {0, 0, -1}}, kInfinity).has_value());
}

TEST(GridDegenerate, ZeroPrimitivesNeverHit) {
  Grid grid;
  grid.build({}, {}, GridSettings{});
  EXPECT_EQ(grid.cellCount(), 1u);
  TraversalStats stats;
  EXPECT_FALSE(grid.intersect(Ray{{0, 0, 0}, {1, 0, 0}}, kInfinity, &stats));
  EXPECT_FALSE(grid.occluded(Ray{{0, 0, 0}, {1, 0, 0}}, kInfinity, &stats));
  EXPECT_EQ(stats.primTests, 0u);
  EXPECT_EQ(grid.occupancy().totalRefs, 0u);
  grid.build({}, {}, GridSettings{{8, 8, 8}});
  EXPECT_FALSE(grid.intersect(Ray{{0, 0, 0}, {1, 0, 0}}, kInfinity, nullptr));
}

TEST(GridDegenerate, OnePrimitiveAndAllPrimitivesAtOnePoint) {
  Sphere s;
  s.center = {3, 4, 5};
  s.radius = 0.5;
  const std::vector<Sphere> one{s};
  for (GridResolution res : {GridResolution{}, GridResolution{1, 1, 1}, GridResolution{9, 9, 9}}) {
    Grid grid;
    grid.build({}, one, GridSettings{res});
    const auto h = grid.intersect(Ray{{3, 4, 0}, {0, 0, 1}}, kInfinity, nullptr);
    ASSERT_TRUE(h) << res.str();
    EXPECT_EQ(h->t, 4.5);
    EXPECT_TRUE(grid.occluded(Ray{{3, 4, 0}, {0, 0, 1}}, 5, nullptr));
    EXPECT_FALSE(grid.occluded(Ray{{3, 4, 0}, {0, 0, 1}}, 4.5, nullptr));  // t must be < tmax
  }
  // Zero-area triangles at one point and zero-radius spheres there: a valid grid, and the
  // same answers as brute force (a ray exactly through a zero-radius sphere touches it).
  const std::vector<Triangle> points(10, Triangle::fromVertices({1, 1, 1}, {1, 1, 1}, {1, 1, 1}));
  Sphere dot;
  dot.center = {1, 1, 1};
  dot.radius = 0;
  const std::vector<Sphere> dots(3, dot);
  for (GridResolution res : {GridResolution{}, GridResolution{4, 4, 4}}) {
    Grid grid;
    grid.build(points, dots, GridSettings{res});
    EXPECT_GT(minComponent(grid.bounds().size()), 0);
    for (const Ray& r : {Ray{{0, 0, 0}, {1, 1, 1}}, Ray{{1, 1, 0}, {0, 0, 1}}, Ray{{0, 0, 0}, {1, 1, 1.1}}}) {
      const auto expected = testing::bruteForce(points, dots, r, kInfinity);
      const auto got = grid.intersect(r, kInfinity, nullptr);
      ASSERT_EQ(expected.has_value(), got.has_value());
      if (got) {
        EXPECT_EQ(got->prim, expected->prim);
      }
    }
    EXPECT_FALSE(grid.intersect(Ray{{0, 0, 0}, {1, 1, 1.1}}, kInfinity, nullptr));
  }
}

TEST(GridDegenerate, SingleQuadGetsOneCellAcrossItsPlane) {
  const std::vector<Triangle> quad{Triangle::fromVertices({0, 2, 0}, {10, 2, 0}, {10, 2, 10}),
                                   Triangle::fromVertices({0, 2, 0}, {10, 2, 10}, {0, 2, 10})};
  Grid grid;
  grid.build(quad, {}, GridSettings{});
  EXPECT_EQ(grid.resolution().ny, 1);
  const auto h = grid.intersect(Ray{{3, 5, 7}, {0, -1, 0}}, kInfinity, nullptr);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->t, 3);
  // Grazing: in the quad's plane the determinant is zero and nothing is hit.
  EXPECT_FALSE(grid.intersect(Ray{{-1, 2, 5}, {1, 0, 0}}, kInfinity, nullptr));
}

TEST(GridDegenerate, NonFiniteRaysAndTmaxMissQuietly) {
  const auto scene = testing::randomTriangles(50, 0.2, 3);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(grid.intersect(Ray{{0.5, 0.5, 0.5}, {nan, 0, 1}}, kInfinity, nullptr));
  EXPECT_FALSE(grid.intersect(Ray{{nan, 0.5, 0.5}, {0, 0, 1}}, kInfinity, nullptr));
  EXPECT_FALSE(grid.intersect(Ray{{0.5, 0.5, 0.5}, {0, 0, 1}}, nan, nullptr));
  EXPECT_FALSE(grid.intersect(Ray{{0.5, 0.5, 0.5}, {0, 0, 0}}, kInfinity, nullptr));
  EXPECT_FALSE(grid.occluded(Ray{{0.5, 0.5, 0.5}, {0, 0, 1}}, 0, nullptr));
}

// Requires the grid's nearest hit on r to exist and be the brute force's; returns its t and what
// the walk counted.
std::pair<double, TraversalStats> expectBruteForceHit(const Grid& grid, std::span<const Triangle> tris,
                                                      std::span<const Sphere> spheres, const Ray& r) {
  TraversalStats stats;
  const auto h = grid.intersect(r, kInfinity, &stats);
  const auto expected = testing::bruteForce(tris, spheres, r, kInfinity);
  EXPECT_TRUE(h);
  EXPECT_TRUE(expected);
  if (!h || !expected) return {0, stats};
  EXPECT_EQ(h->prim, expected->prim);
  EXPECT_EQ(h->t, expected->t);
  EXPECT_TRUE(grid.occluded(r, kInfinity, nullptr));
  return {h->t, stats};
}

// A grid without the nested level, for tests about the top cells themselves.
GridSettings flatGrid(GridResolution res) {
  GridSettings s;
  s.resolution = res;
  s.nestedLambda = 0;
  return s;
}

TEST(GridMailbox, ASphereSpanningManyCellsIsTestedOncePerRay) {
  // One big sphere in a 64^3 grid; rays that cross hundreds of the cells holding it.
  Sphere big;
  big.center = {0.5, 0.5, 0.5};
  big.radius = 0.45;
  const std::vector<Sphere> spheres{big};
  Grid grid;
  grid.build({}, spheres, GridSettings{{64, 64, 64}});
  EXPECT_EQ(grid.occupancy().multiCellPrims, 1u);
  testing::Draw d(4);
  for (int i = 0; i < 500; ++i) {
    const Ray r{grid.bounds().center() + d.direction() * 3, d.direction()};
    TraversalStats stats;
    (void)grid.intersect(r, kInfinity, &stats);
    EXPECT_LE(stats.primTests, 1u);
    TraversalStats occ;
    (void)grid.occluded(r, kInfinity, &occ);
    EXPECT_LE(occ.primTests, 1u);
  }
}

TEST(GridMailbox, TrianglesAreRetestedInEveryLeafYetTheAnswerStaysExact) {
  // Triangles skip the mailbox (a retest is cheaper than the lookup): a huge triangle met in many
  // cells is tested in each, and the nearest hit is still the brute force's.
  const std::vector<Triangle> tris{Triangle::fromVertices({0, 0, 0}, {1, 0, 1}, {0, 1, 1}),
                                   Triangle::fromVertices({0, 0, 0.2}, {1, 0, 0.2}, {0, 1, 0.2})};
  Grid grid;
  grid.build(tris, {}, GridSettings{{64, 64, 64}});
  testing::Draw d(5);
  for (int i = 0; i < 500; ++i) {
    const Ray r{grid.bounds().center() + d.direction() * 3, d.direction()};
    const auto expected = testing::bruteForce(tris, {}, r, kInfinity);
    const auto h = grid.intersect(r, kInfinity, nullptr);
    ASSERT_EQ(h.has_value(), expected.has_value());
    if (h) {
      EXPECT_EQ(h->prim, expected->prim);
      EXPECT_EQ(h->t, expected->t);
    }
    EXPECT_EQ(grid.occluded(r, kInfinity, nullptr), expected.has_value());
  }
}

// n spheres of radius 0.4 about (0.5, 0.5, 0.5), their centres 10^-4 apart on a grid `perRow` wide in y, z.
std::vector<Sphere> nearlyConcentricSpheres(int n, int perRow) {
  std::vector<Sphere> spheres;
  for (int i = 0; i < n; ++i) {
    Sphere s;
    s.center = {0.5, 0.5 + 1e-4 * (i % perRow), 0.5 + 1e-4 * (i / perRow)};
    s.radius = 0.4;
    spheres.push_back(s);
  }
  return spheres;
}

TEST(GridMailbox, StaysExactWhenARayMeetsHundredsOfMultiCellSpheres) {
  // 690 big spheres, nearly concentric, each in 160 of the 200 cells; a ray along x beside them
  // meets every one in every cell and must test each once (the table grows past 40 entries).
  const std::vector<Sphere> spheres = nearlyConcentricSpheres(690, 30);
  Grid grid;
  grid.build({}, spheres, flatGrid({200, 1, 1}));  // nested grids would resolve the ray clear of the spheres
  TraversalStats stats;
  const double beside = grid.bounds().lo.y + 1e-3;  // in the box, outside every sphere
  EXPECT_FALSE(grid.intersect(Ray{{-1, beside, beside}, {1, 0, 0}}, kInfinity, &stats));
  EXPECT_EQ(stats.primTests, 690u);
}

TEST(GridMailbox, PastItsCapacityASphereMayBeRetestedButTheAnswerStaysExact) {
  // 1500 spheres in most of 100 cells, then a wall that is hit: more distinct multi-cell
  // primitives than the mailbox holds.
  const std::vector<Sphere> spheres = nearlyConcentricSpheres(1500, 40);
  const std::vector<Triangle> tris{Triangle::fromVertices({0.95, -1, -1}, {0.95, 3, -1}, {0.95, -1, 3})};
  Grid grid;
  grid.build(tris, spheres, flatGrid({100, 1, 1}));
  const double beside = 0.1 + 1e-3;
  const auto [t, stats] = expectBruteForceHit(grid, tris, spheres, Ray{{-1, beside, beside}, {1, 0, 0}});
  EXPECT_GE(stats.primTests, 1501u);
}

TEST(GridTraversal, StopsInTheCellOfTheNearestHit) {
  const auto scene = testing::teapotInStadium(40, 1e3);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{});
  TraversalStats stats;
  const auto h = grid.intersect(Ray{{0, 10, 0}, {0, -1, 0}}, kInfinity, &stats);
  ASSERT_TRUE(h);
  EXPECT_LT(h->t, 9);  // the top of the object, not the floor
  // Straight down a column: the column's cells, not the whole grid.
  EXPECT_LE(stats.cellsVisited, std::uint64_t(grid.resolution().ny) + 1);
  TraversalStats all;
  (void)grid.intersect(Ray{{0, 10, 0}, {0, -1, 0}}, 0.5, &all);
  EXPECT_LE(all.cellsVisited, 2u);  // tmax inside the first cell's reach
}

TEST(GridTraversal, CountsOnlyWhatHappened) {
  const auto scene = testing::randomTriangles(500, 0.05, 5);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{{10, 10, 10}});
  TraversalStats stats;
  (void)grid.intersect(Ray{{-5, -5, -5}, {-1, 0, 0}}, kInfinity, &stats);  // misses the box
  EXPECT_EQ(stats.cellsVisited, 0u);
  EXPECT_EQ(stats.primTests, 0u);
  (void)grid.intersect(Ray{{0.55, 0.55, -1}, {0, 0, 1}}, kInfinity, &stats);
  EXPECT_GE(stats.cellsVisited, 1u);
  EXPECT_LE(stats.cellsVisited, 10u);
}

TEST(GridOccupancy, SumsAgreeWithTheCells) {
  const auto scene = testing::awkwardMix(6);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{{7, 3, 11}});
  const GridStats s = grid.occupancy();
  std::size_t total = 0, nonEmpty = 0, maxRefs = 0;
  for (int z = 0; z < 11; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 7; ++x) {
        const auto c = grid.cell(x, y, z);
        total += c.size();
        nonEmpty += !c.empty();
        maxRefs = std::max(maxRefs, c.size());
        for (std::size_t i = 1; i < c.size(); ++i)
          EXPECT_LT(gridref::key(c[i - 1]), gridref::key(c[i]));  // ascending, no duplicates
      }
  EXPECT_EQ(s.cells, 231u);
  EXPECT_EQ(s.totalRefs, total);
  EXPECT_EQ(s.nonEmptyCells, nonEmpty);
  EXPECT_EQ(s.maxRefsPerCell, maxRefs);
  EXPECT_DOUBLE_EQ(s.meanRefsPerCell, double(total) / 231);
  EXPECT_GE(grid.buildSeconds(), 0);
}

TEST(GridOutliers, AHugeFloorStaysOutOfTheCellsAndIsStillHit) {
  const auto scene = testing::teapotInStadium(30, 1e3);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{});
  ASSERT_EQ(grid.outliers().size(), 2u);
  EXPECT_EQ(grid.occupancy().outliers, 2u);
  EXPECT_EQ(grid.outliers()[0], scene.triangles.size() - 2);
  EXPECT_LT(grid.bounds().hi.x, 2);  // the grid covers the object, not the floor
  TraversalStats stats;
  const auto floor = grid.intersect(Ray{{500, 5, 500}, {0, -1, 0}}, kInfinity, &stats);
  ASSERT_TRUE(floor);
  EXPECT_EQ(floor->t, 5);
  EXPECT_EQ(stats.cellsVisited, 0u);  // misses the grid, tests only the outliers
  EXPECT_EQ(stats.primTests, 2u);
  EXPECT_TRUE(grid.occluded(Ray{{500, 5, 500}, {0, -1, 0}}, 6, nullptr));
  EXPECT_FALSE(grid.occluded(Ray{{500, 5, 500}, {0, -1, 0}}, 5, nullptr));
  // An ordinary scene has none, and neither has a tiny one.
  const auto mesh = testing::denseMesh(20, 0);
  grid.build(mesh.triangles, mesh.spheres, GridSettings{});
  EXPECT_TRUE(grid.outliers().empty());
  const auto few = testing::teapotInStadium(3, 1e3);
  grid.build(few.triangles, few.spheres, GridSettings{});
  EXPECT_TRUE(grid.outliers().empty());
}

TEST(GridLeafPairs, OddTriangleRunsRepeatTheirLastTriangle) {
  // Leaves: empty; one triangle; two; three and a sphere; spheres only; five triangles.
  const std::uint32_t s = gridref::kSphereBit;
  const std::vector<std::uint32_t> refs{7, 1, 2, 3, 4, 5, s | 9, s | 1, s | 2, 10, 11, 12, 13, 14};
  const std::vector<std::uint32_t> offsets{0, 0, 1, 3, 7, 9, 14};
  std::vector<std::uint32_t> paired(refs.size() + offsets.size(), 0xdeadu);
  std::uint32_t at = 0;
  std::vector<std::uint32_t> pairedOffsets{0};
  for (std::size_t l = 0; l + 1 < offsets.size(); ++l) {
    const std::uint32_t* begin = refs.data() + offsets[l];
    const std::uint32_t* end = refs.data() + offsets[l + 1];
    copyPairedLeaf(begin, end, paired.data() + at);
    at += pairedSize(begin, end);
    pairedOffsets.push_back(at);
  }
  EXPECT_EQ(pairedOffsets, (std::vector<std::uint32_t>{0, 0, 2, 4, 9, 11, 17}));
  paired.resize(at);
  EXPECT_EQ(paired, (std::vector<std::uint32_t>{7, 7, 1, 2, 3, 4, 5, 5, s | 9, s | 1, s | 2, 10, 11, 12, 13, 14, 14}));
}

// The nested level on one top cell, nested and flat: every leaf is the exact test's cells in key
// order, its triangle run padded to even, with the multi-cell bit where a primitive lies in
// several leaves, and the cell's box holds every primitive.
TEST(GridLeafLevel, LeavesAreTheExactCellsInKeyOrderPaddedToPairs) {
  testing::GeneratedScene scene = testing::randomTriangles(41, 0.12, 7);
  for (int i = 0; i < 5; ++i) scene.spheres.push_back(Sphere{Vec3(0.2 * i + 0.1, 0.5, 0.5), 0.07});
  const Box bounds = cushionedBounds(scene.bounds());
  const GridResolution res{1, 1, 1};
  std::vector<std::uint32_t> offsets{0}, refs;
  for (std::uint32_t i = 0; i < scene.triangles.size(); ++i) refs.push_back(i);
  for (std::uint32_t i = 0; i < scene.spheres.size(); ++i) refs.push_back(gridref::kSphereBit | i);
  offsets.push_back(std::uint32_t(refs.size()));
  const Binner top(bounds, res);
  const TopBinning in{scene.triangles,         scene.spheres,   res,     bounds.lo, bounds.size(),
                      Vec3(1) / bounds.size(), top.magnitude(), offsets, refs};
  for (const bool nest : {true, false}) {
    SCOPED_TRACE(nest ? "nested" : "flat");
    const std::optional<LeafLevel> level = buildLeafLevel(in, GridSettings{}, nest);
    ASSERT_TRUE(level);
    const GridTopCell& tc = level->top[0];
    const std::size_t leaves = std::size_t(tc.n[0]) * tc.n[1] * tc.n[2];
    EXPECT_EQ(leaves > 1, nest);
    ASSERT_EQ(level->leafOffsets.size(), leaves + 1);
    // The expected leaves, from the exact tests on every nested cell.
    std::vector<std::vector<std::uint32_t>> expected(leaves);
    const Binner sub(bounds.lo, bounds.size(), Vec3(1) / bounds.size(), tc.n, top.magnitude());
    for (std::uint32_t ref : refs) {
      std::vector<std::size_t> cells;
      auto emit = [&](std::size_t l) { cells.push_back(l); };
      if (ref & gridref::kSphereBit)
        sub.sphere(scene.spheres[ref & gridref::kIndexMask], emit);
      else
        sub.triangleByExactTests(scene.triangles[ref], emit);
      for (std::size_t l : cells) expected[l].push_back(ref | (cells.size() > 1 ? gridref::kMultiCellBit : 0));
    }
    std::size_t padded = 0;
    for (std::size_t l = 0; l < leaves; ++l) {
      const std::vector<std::uint32_t> leaf(level->leafRefs.begin() + level->leafOffsets[l],
                                            level->leafRefs.begin() + level->leafOffsets[l + 1]);
      std::vector<std::uint32_t> want = expected[l];
      const std::uint32_t triangles = triangleRun(want.data(), want.data() + want.size());
      if (triangles % 2) {
        want.insert(want.begin() + triangles, want[triangles - 1]);
        ++padded;
      }
      EXPECT_EQ(leaf, want) << "leaf " << l;
    }
    EXPECT_GT(padded, 0u);  // the scene exercises the padding
    // The box: every primitive inside, in 255ths of the frame.
    const CellBoxFrame frame = cellBoxFrame(bounds.size(), top.magnitude());
    for (const Box& b : [&] {
           std::vector<Box> boxes;
           for (const Triangle& t : scene.triangles) boxes.push_back(t.bounds());
           for (const Sphere& s : scene.spheres) boxes.push_back(s.bounds());
           return boxes;
         }())
      for (int a = 0; a < 3; ++a) {
        EXPECT_LE(bounds.lo[a] - frame.growth[a] + tc.box[a] * frame.step[a], b.lo[a]);
        EXPECT_GE(bounds.lo[a] - frame.growth[a] + tc.box[3 + a] * frame.step[a], b.hi[a]);
      }
    EXPECT_LT(tc.box[0] + tc.box[1] + tc.box[2], 3 * 8);  // and it is tight: near the frame's corner
  }
}

// A cell box's bytes: truncation after the clip stands in for std::floor and std::ceil before it,
// on whole steps (and a step's neighbours), signed zeros, fractions and values past either end.
TEST(GridCellBoxes, StepsRoundAsFloorAndCeilingClippedToTheFrame) {
  std::vector<double> steps{0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, 255.5, 254.999, 1e10, -1e10};
  for (int k = -3; k <= 258; ++k)
    for (double q : {double(k), std::nextafter(double(k), -1e9), std::nextafter(double(k), 1e9), k + 0.5})
      steps.push_back(q);
  for (const double q : steps) {
    EXPECT_EQ(stepsBelow(q), std::uint8_t(std::clamp(std::floor(q), 0.0, 255.0))) << q;
    EXPECT_EQ(stepsAbove(q), std::uint8_t(std::clamp(std::ceil(q), 0.0, 255.0))) << q;
  }
}

// The nested level plans the leaf blocks before it lays its leaves out (build_nested.cpp): the
// result must be what addLeafBlocks() gives the level built without them, array for array, with
// every crowded leaf blocked and with a memory limit that leaves room for only some of them.
// Top cells crowded (nested) and sparse (one leaf each), leaves in one piece and broken up.
TEST(GridLeafLevel, BlocksPlannedBeforeTheLayoutAreThoseAddedAfter) {
  testing::GeneratedScene scene = testing::randomTriangles(700, 0.25, 11);
  for (int i = 0; i < 40; ++i) scene.triangles.push_back(scene.triangles[std::size_t(i) * 3]);  // crowd some leaves
  for (int i = 0; i < 6; ++i) scene.spheres.push_back(Sphere{Vec3(0.15 * i + 0.1, 0.3, 0.6), 0.05});
  const Box bounds = cushionedBounds(scene.bounds());
  const GridResolution res{4, 4, 3};
  const Binner top(bounds, res);
  std::vector<std::vector<std::uint32_t>> cells(48);
  auto add = [&](std::uint32_t ref, auto bin) {
    std::vector<std::size_t> in;
    bin([&](std::size_t c) { in.push_back(c); });
    for (std::size_t c : in) cells[c].push_back(ref | (in.size() > 1 ? gridref::kMultiCellBit : 0));
  };
  for (std::uint32_t i = 0; i < scene.triangles.size(); ++i)
    add(i, [&](auto emit) { top.triangle(scene.triangles[i], emit); });
  for (std::uint32_t i = 0; i < scene.spheres.size(); ++i)
    add(gridref::kSphereBit | i, [&](auto emit) { top.sphere(scene.spheres[i], emit); });
  std::vector<std::uint32_t> offsets{0}, refs;
  for (const auto& c : cells) {
    refs.insert(refs.end(), c.begin(), c.end());
    offsets.push_back(std::uint32_t(refs.size()));
  }
  Vec3 cell, inv;
  for (int a = 0; a < 3; ++a) {
    const int n = a == 0 ? res.nx : (a == 1 ? res.ny : res.nz);
    cell[a] = bounds.size()[a] / n;
    inv[a] = n / bounds.size()[a];
  }
  const TopBinning in{scene.triangles, scene.spheres, res, bounds.lo, cell, inv, top.magnitude(), offsets, refs};
  for (const bool nest : {true, false}) {
    std::optional<LeafLevel> plain = buildLeafLevel(in, GridSettings{}, nest, false);
    ASSERT_TRUE(plain);
    if (nest) {
      EXPECT_GT(plain->nestedGrids, 0u);
      EXPECT_LT(plain->nestedGrids, plain->top.size() - 4);  // and unsplit cells
    }
    const std::size_t used =
        twoLevelMemoryBytes(plain->top.size(), plain->leafOffsets.size() - 1, plain->leafRefs.size());
    // All the crowded leaves' blocks; then room for a third of their bytes.
    std::size_t room = std::size_t(1) << 30, allBlocked = 0;
    for (int pass = 0; pass < 2; ++pass) {
      SCOPED_TRACE(::testing::Message() << (nest ? "nested" : "flat") << ", room " << room);
      GridSettings settings;
      settings.memoryLimitBytes = used + room;
      std::optional<LeafLevel> after = buildLeafLevel(in, settings, nest, false);
      ASSERT_TRUE(after);
      const LeafBlocks added = addLeafBlocks(scene.triangles, after->leafOffsets, after->leafRefs, room);
      const std::optional<LeafLevel> planned = buildLeafLevel(in, settings, nest, true);
      ASSERT_TRUE(planned);
      ASSERT_GT(added.blockedLeaves, 0u);
      if (pass == 0) allBlocked = added.blockedLeaves;
      if (pass == 1) {
        EXPECT_LT(added.blockedLeaves, allBlocked);  // only the most crowded leaves
      }
      EXPECT_EQ(planned->blocks.blockedLeaves, added.blockedLeaves);
      EXPECT_EQ(planned->blocks.minTriangles, added.minTriangles);
      EXPECT_TRUE(std::equal(planned->leafOffsets.begin(), planned->leafOffsets.end(), after->leafOffsets.begin(),
                             after->leafOffsets.end()));
      EXPECT_TRUE(std::equal(planned->leafRefs.begin(), planned->leafRefs.end(), after->leafRefs.begin(),
                             after->leafRefs.end()));
      ASSERT_EQ(planned->blocks.quads.size(), added.quads.size());
      EXPECT_EQ(
          std::memcmp(planned->blocks.quads.data(), added.quads.data(), added.quads.size() * sizeof(TriangleQuad)), 0);
      room = (added.quads.size() * sizeof(TriangleQuad) + 2 * sizeof(std::uint32_t) * added.blockedLeaves) / 3;
    }
  }
}

TEST(GridCellBox, ARayCrossingAnOccupiedCellAwayFromItsPrimitivesTestsNone) {
  // Cell (0, 0, 0) of a 2x2x2 grid holds four triangles in its corner near the origin, the far
  // cell one more; the rest is empty. A ray down the z axis through (0.4, 0.4) crosses the
  // occupied cell where nothing is: its box skips the tests. One through the corner hits.
  std::vector<Triangle> tris;
  for (int i = 0; i < 4; ++i) {
    const double z = 0.02 * i;
    tris.push_back(Triangle::fromVertices({0, 0, z}, {0.1, 0, z}, {0, 0.1, z}));
  }
  tris.push_back(Triangle::fromVertices({1, 1, 1}, {0.9, 1, 1}, {1, 0.9, 1}));
  Grid grid;
  grid.build(tris, {}, flatGrid({2, 2, 2}));
  ASSERT_EQ(grid.cell(0, 0, 0).size(), 4u);
  TraversalStats stats;
  const Ray past{{0.4, 0.4, -1}, {0, 0, 1}};
  EXPECT_FALSE(grid.intersect(past, kInfinity, &stats));
  EXPECT_FALSE(grid.occluded(past, kInfinity, &stats));
  EXPECT_EQ(stats.primTests, 0u);
  EXPECT_GE(stats.cellsVisited, 2u);  // it did cross the occupied cell
  const auto [t, through] = expectBruteForceHit(grid, tris, {}, Ray{{0.02, 0.03, -1}, {0, 0, 1}});
  EXPECT_DOUBLE_EQ(t, 1.0);
  EXPECT_GE(through.primTests, 4u);
  // Grazing the box's faces exactly, along them: still the brute force's answer.
  for (const double x : {0.0, 0.1, 0.05})
    for (const double y : {0.0, 0.1, 0.05}) {
      const Ray along{{x, y, -1}, {0, 0, 1}};
      const auto h = grid.intersect(along, kInfinity, nullptr);
      const auto expected = testing::bruteForce(tris, {}, along, kInfinity);
      ASSERT_EQ(bool(h), bool(expected)) << x << "," << y;
      if (h) {
        EXPECT_EQ(h->t, expected->t) << x << "," << y;
      }
    }
}

// Rows of 23 cells take 16 bytes at a time with an overlapping last lane, of 32 whole lanes, of 7
// none (build_distances.cpp).
class GridEmptySpaceRows : public ::testing::TestWithParam<GridResolution> {};

TEST_P(GridEmptySpaceRows, DistancesAreExactChebyshevDistancesToTheNearestOccupiedCellAhead) {
  // Sparse spheres: most cells empty, at all sorts of distances from the occupied ones.
  const auto scene = testing::randomSpheres(12, 0.02, 9);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, flatGrid(GetParam()));
  const GridResolution n = grid.resolution();
  std::vector<std::array<int, 3>> occupied;
  for (int z = 0; z < n.nz; ++z)
    for (int y = 0; y < n.ny; ++y)
      for (int x = 0; x < n.nx; ++x)
        if (!grid.cell(x, y, z).empty()) occupied.push_back({x, y, z});
  ASSERT_FALSE(occupied.empty());
  // Per octant: only the occupied cells ahead count, those whose offset from the cell has the
  // octant's sign (or zero) on every axis.
  for (int octant = 0; octant < 8; ++octant) {
    const int s[3] = {octant & 1 ? -1 : 1, octant & 2 ? -1 : 1, octant & 4 ? -1 : 1};
    int largest = 0, unbounded = 0;
    for (int z = 0; z < n.nz; ++z)
      for (int y = 0; y < n.ny; ++y)
        for (int x = 0; x < n.nx; ++x) {
          const int c[3] = {x, y, z};
          int d = 255;
          for (const auto& o : occupied) {
            int k = 0;
            bool ahead = true;
            for (int a = 0; a < 3; ++a) {
              ahead = ahead && (o[a] - c[a]) * s[a] >= 0;
              k = std::max(k, std::abs(o[a] - c[a]));
            }
            if (ahead) d = std::min(d, k);
          }
          ASSERT_EQ(grid.emptyDistance(x, y, z, octant), d) << x << "," << y << "," << z << " octant " << octant;
          if (d == 255)
            ++unbounded;
          else
            largest = std::max(largest, d);
        }
    EXPECT_GE(largest, 5) << octant;    // the scene exercised long distances, not only neighbours
    EXPECT_GT(unbounded, 0) << octant;  // and cells with nothing ahead at all
  }
}

INSTANTIATE_TEST_SUITE_P(GridEmptySpace, GridEmptySpaceRows,
                         ::testing::Values(GridResolution{23, 17, 29}, GridResolution{32, 11, 19},
                                           GridResolution{7, 29, 23}));

TEST(GridEmptySpace, WhatLiesBehindARayDoesNotShortenItsLeaps) {
  // A wall of small triangles at x = 0 and one target at the far corner of a 100^3 grid. A ray
  // leaving the wall (a shadow ray's shape) has the wall right behind it all the way: with one
  // symmetric distance field its leaps would stay short near the wall; with a field per octant the
  // first leap takes it most of the way.
  std::vector<Triangle> tris;
  for (int j = 0; j < 20; ++j)
    for (int k = 0; k < 20; ++k)
      tris.push_back(Triangle::fromVertices({0, j * 0.05, k * 0.05}, {0, j * 0.05 + 0.04, k * 0.05},
                                            {0, j * 0.05, k * 0.05 + 0.04}));
  tris.push_back(Triangle::fromVertices({1, 0.97, 0.97}, {1, 1, 0.97}, {1, 0.97, 1}));
  Grid grid;
  grid.build(tris, {}, flatGrid({100, 100, 100}));
  const Ray r{{1e-3, 0.02, 0.02}, normalize(Vec3{0.999, 0.96, 0.96})};
  const auto [t, stats] = expectBruteForceHit(grid, tris, {}, r);
  EXPECT_LE(stats.cellsVisited, 6u);  // 3 with a field per octant; 15 with one symmetric field
  EXPECT_FALSE(grid.occluded(r, t * 0.5, nullptr));
}

TEST(GridEmptySpace, ARayLeapsAcrossEmptySpaceToTheHit) {
  // Two small triangles in opposite corners of a 100^3 grid; a ray from one to the other crosses
  // about 300 cells, nearly all empty, and visits a handful.
  const std::vector<Triangle> tris{
      Triangle::fromVertices({0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}),
      Triangle::fromVertices({1, 1, 1}, {0.99, 1, 1}, {1, 0.99, 1}),
      Triangle::fromVertices({0.97, 0.97, 0.995}, {1.01, 0.97, 0.995}, {0.97, 1.01, 0.995})};
  Grid grid;
  grid.build(tris, {}, flatGrid({100, 100, 100}));
  const Ray r{{0.002, 0.003, 0.001}, normalize(Vec3{0.98, 0.981, 0.99})};
  const auto [t, stats] = expectBruteForceHit(grid, tris, {}, r);
  EXPECT_LT(stats.cellsVisited, 40u);
  EXPECT_FALSE(grid.occluded(r, t * 0.5, nullptr));
}

TEST(GridNesting, CrowdedCellsGetNestedGridsAndSparseOnesDoNot) {
  // A dense mesh in one corner and a lone triangle far away, under a coarse top grid.
  auto scene = testing::denseMesh(30, 0);
  scene.triangles.push_back(Triangle::fromVertices({5, 5, 5}, {5.01, 5, 5}, {5, 5.01, 5}));
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{{4, 4, 4}});
  const GridStats s = grid.occupancy();
  EXPECT_GT(s.nestedGrids, 0u);
  EXPECT_GT(s.leafCells, s.nonEmptyCells);
  EXPECT_LT(s.maxRefsPerLeaf, s.maxRefsPerCell);
  EXPECT_EQ(grid.nestedResolution(3, 3, 3), (GridResolution{1, 1, 1}));  // the lone triangle
  EXPECT_EQ(grid.nestedResolution(-1, 0, 0), (GridResolution{0, 0, 0}));
  // The union of a top cell's leaves is what the top level binned there.
  Grid flat;
  flat.build(scene.triangles, scene.spheres, flatGrid({4, 4, 4}));
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) {
        const auto nested = grid.cell(x, y, z), top = flat.cell(x, y, z);
        // A leaf can only drop a primitive that touches its top cell within the top margin.
        EXPECT_LE(nested.size(), top.size());
        EXPECT_GE(nested.size() + 2, top.size());
        EXPECT_TRUE(std::includes(top.begin(), top.end(), nested.begin(), nested.end()));
      }
}

TEST(GridNesting, LongThinPrimitivesGetACoarserNestedGrid) {
  // 100 slivers along the cell's diagonal, each touching every cell of any nested grid by its
  // bounding box: the nested grid is coarsened until that count is at most 16 per reference.
  std::vector<Triangle> tris;
  for (int i = 0; i < 100; ++i) {
    const double s = 1e-3 * i;
    tris.push_back(Triangle::fromVertices({s, 0, 0}, {1, 1, 1 - s}, {1, 1 - 1e-3, 1 - s}));
  }
  Grid grid;
  grid.build(tris, {}, GridSettings{{1, 1, 1}});
  const GridResolution n = grid.nestedResolution(0, 0, 0);
  EXPECT_GT(n.nx * n.ny * n.nz, 1);
  EXPECT_LE(n.nx * n.ny * n.nz, 16);
  testing::Draw d(8);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    // Aimed at a point of one sliver, from anywhere around it.
    const Triangle& t = tris[std::size_t(i) % tris.size()];
    const Vec3 target = t.p0 + t.e1 * 0.5 + t.e2 * 0.25, dir = d.direction();
    const Ray r{target - dir * 3, dir};
    const auto expected = testing::bruteForce(tris, {}, r, kInfinity);
    const auto h = grid.intersect(r, kInfinity, nullptr);
    ASSERT_EQ(h.has_value(), expected.has_value());
    if (h) {
      EXPECT_EQ(h->t, expected->t);
    }
    hits += h.has_value();
  }
  EXPECT_GT(hits, 10);
}

TEST(GridBinning, BigDiagonalTriangleDoesNotFillItsWholeBox) {
  const std::vector<Triangle> tris{Triangle::fromVertices({0, 0, 0}, {1, 1, 0}, {0, 1, 1}),
                                   Triangle::fromVertices({1, 0, 1}, {1, 1, 0}, {0, 0, 0})};
  Grid grid;
  grid.build(tris, {}, GridSettings{{32, 32, 32}});
  // A plane cuts about 3·n² of n³ cells; the bounding boxes would give 2·n³.
  EXPECT_LT(grid.occupancy().totalRefs, std::size_t(2 * 5 * 32 * 32));
}

}  // namespace
}  // namespace raygrid
