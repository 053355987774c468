// The nested level against a plain restatement of it: every crowded cell's resolution is the growth
// cap's, and every leaf holds, in key order and padded to pairs, the references the exact test puts
// in its cell; for long thin facets, small, degenerate and boundary-hugging triangles, and spheres.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "raygrid/accel/grid/build_binner.h"
#include "raygrid/accel/grid/build_nested.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

// The growth cap as docs/grid.md states it: references counted by their boxes at most 16 times the
// cell's own.
constexpr std::size_t kGrowthCap = 16;

// The top level's binning, by the exact tests, in the form the nested level takes.
struct TopLevel {
  std::vector<std::uint32_t> offsets, refs;
  TopBinning binning;
};

TopLevel binTopLevel(const testing::GeneratedScene& s, GridResolution res) {
  const Box bounds = s.bounds();
  const Binner top(bounds, res);
  const std::size_t cells = std::size_t(res.nx) * res.ny * res.nz;
  std::vector<std::vector<std::uint32_t>> perCell(cells);
  auto add = [&](std::uint32_t key, const std::vector<std::size_t>& in) {
    for (std::size_t c : in) perCell[c].push_back(in.size() > 1 ? key | gridref::kMultiCellBit : key);
  };
  std::vector<std::size_t> in;
  auto emit = [&](std::size_t c) { in.push_back(c); };
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    in.clear();
    top.triangleByExactTests(s.triangles[i], emit);
    add(std::uint32_t(i), in);
  }
  for (std::size_t i = 0; i < s.spheres.size(); ++i) {
    in.clear();
    top.sphere(s.spheres[i], emit);
    add(gridref::kSphereBit | std::uint32_t(i), in);
  }
  TopLevel out;
  out.offsets.push_back(0);
  for (const auto& cell : perCell) {
    out.refs.insert(out.refs.end(), cell.begin(), cell.end());
    out.offsets.push_back(std::uint32_t(out.refs.size()));
  }
  const Vec3 size = bounds.size();
  const Vec3 cell{size.x / res.nx, size.y / res.ny, size.z / res.nz};
  const Vec3 inv{res.nx / size.x, res.ny / size.y, res.nz / size.z};
  out.binning = {s.triangles, s.spheres, res, bounds.lo, cell, inv, top.magnitude(), out.offsets, out.refs};
  return out;
}

// Top cell c's nested binner, its corner as the walk computes it.
Binner nestedBinner(const TopBinning& in, std::size_t c, GridResolution sub) {
  const std::size_t nx = std::size_t(in.res.nx), ny = std::size_t(in.res.ny);
  const Vec3 corner{in.lo.x + double(c % nx) * in.cellSize.x, in.lo.y + double(c / nx % ny) * in.cellSize.y,
                    in.lo.z + double(c / (nx * ny)) * in.cellSize.z};
  const std::uint8_t n[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
  return Binner(corner, in.cellSize, in.invCellSize, n, in.magnitude);
}

Box referenceBounds(const TopBinning& in, std::uint32_t ref) {
  const std::uint32_t index = ref & gridref::kIndexMask;
  return ref & gridref::kSphereBit ? in.spheres[index].bounds() : in.triangles[index].bounds();
}

std::size_t cellsOf(GridResolution r) { return std::size_t(r.nx) * r.ny * r.nz; }

// The cell's resolution: the automatic rule's, every axis halved while the references' box cells
// pass the cap.
GridResolution cappedResolution(const TopBinning& in, std::size_t c, std::span<const std::uint32_t> refs, double lambda,
                                bool& capped) {
  GridResolution sub = autoResolution(Box{Vec3(0), in.cellSize}, refs.size(), lambda, kMaxNestedPerAxis);
  capped = false;
  while (cellsOf(sub) > 1) {
    const Binner nested = nestedBinner(in, c, sub);
    std::size_t estimate = 0;
    for (std::uint32_t ref : refs) estimate += nested.boxCells(referenceBounds(in, ref));
    if (estimate <= kGrowthCap * refs.size()) break;
    sub = {(sub.nx + 1) / 2, (sub.ny + 1) / 2, (sub.nz + 1) / 2};
    capped = true;
  }
  return sub;
}

// A leaf's references in key order as laid out: triangles, the last repeated if they are odd,
// then spheres.
std::vector<std::uint32_t> paired(const std::vector<std::uint32_t>& refs) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t r : refs)
    if (!(r & gridref::kSphereBit)) out.push_back(r);
  if (out.size() % 2 == 1) out.push_back(out.back());
  for (std::uint32_t r : refs)
    if (r & gridref::kSphereBit) out.push_back(r);
  return out;
}

struct Checked {
  std::size_t nested = 0, capped = 0, leafRefs = 0;
};

// Builds the leaf level of `s` over a top grid of `res` and compares every top cell's leaves with
// the exact tests' cells, one by one; counts what it compared in `checked`.
void expectLeavesOfExactTests(const testing::GeneratedScene& s, GridResolution res, double lambda, Checked& checked) {
  const TopLevel top = binTopLevel(s, res);
  const TopBinning& in = top.binning;
  GridSettings settings;
  settings.nestedLambda = lambda;
  const std::optional<LeafLevel> level = buildLeafLevel(in, settings, true);
  ASSERT_TRUE(level) << s.name << ": no leaf level";
  auto leaf = [&](std::size_t l) {
    return std::vector<std::uint32_t>(level->leafRefs.begin() + level->leafOffsets[l],
                                      level->leafRefs.begin() + level->leafOffsets[l + 1]);
  };
  for (std::size_t c = 0; c + 1 < top.offsets.size(); ++c) {
    const std::span<const std::uint32_t> refs(top.refs.data() + top.offsets[c], top.offsets[c + 1] - top.offsets[c]);
    const GridTopCell& tc = level->top[c];
    if (refs.empty()) {
      EXPECT_EQ(cellsOf({tc.n[0], tc.n[1], tc.n[2]}), 0u) << s.name << " cell " << c;
      continue;
    }
    bool capped = false;
    const GridResolution sub =
        refs.size() > settings.nestThreshold ? cappedResolution(in, c, refs, lambda, capped) : GridResolution{1, 1, 1};
    const GridResolution got{tc.n[0], tc.n[1], tc.n[2]};
    const GridResolution want = cellsOf(sub) > 1 ? sub : GridResolution{1, 1, 1};
    ASSERT_EQ(got.str(), want.str()) << s.name << " cell " << c << ", " << refs.size() << " references";
    if (cellsOf(want) == 1) {
      EXPECT_EQ(leaf(tc.firstLeaf), paired({refs.begin(), refs.end()})) << s.name << " cell " << c;
      continue;
    }
    ++checked.nested;
    checked.capped += capped;
    // Each reference's nested cells by the exact tests; in several, it is multi-cell.
    const Binner nested = nestedBinner(in, c, want);
    std::vector<std::vector<std::uint32_t>> expected(cellsOf(want));
    std::vector<std::size_t> cells;
    auto emit = [&](std::size_t l) { cells.push_back(l); };
    for (std::uint32_t ref : refs) {
      cells.clear();
      const std::uint32_t index = ref & gridref::kIndexMask;
      if (ref & gridref::kSphereBit)
        nested.sphere(in.spheres[index], emit);
      else
        nested.triangleByExactTests(in.triangles[index], emit);
      for (std::size_t l : cells) expected[l].push_back(cells.size() > 1 ? ref | gridref::kMultiCellBit : ref);
    }
    for (std::size_t l = 0; l < expected.size(); ++l) {
      const std::vector<std::uint32_t> want = paired(expected[l]);
      ASSERT_EQ(leaf(tc.firstLeaf + l), want) << s.name << " cell " << c << " nested leaf " << l;
      checked.leafRefs += want.size();
    }
  }
}

Checked leavesChecked(const testing::GeneratedScene& s, GridResolution res, double lambda) {
  Checked checked;
  expectLeavesOfExactTests(s, res, lambda, checked);
  return checked;
}

// Tessellated cylinders at random orientations: long thin facets, as in the SPD rings, which the
// growth cap coarsens; some along a grid axis (edges parallel to it).
testing::GeneratedScene cylinderFacets(int cylinders, int segments, std::uint64_t seed) {
  testing::GeneratedScene s{"cylinder-facets", {}, {}};
  testing::Draw d(seed);
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  for (int k = 0; k < cylinders; ++k) {
    const Vec3 base = d.inBox(unit);
    const Vec3 axis = k % 4 == 0 ? Vec3(0, 0, 1) : d.direction();
    const double length = d.range(0.3, 0.9), radius = d.range(0.005, 0.03);
    const Vec3 u = normalize(cross(axis, std::abs(axis.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
    const Vec3 v = cross(axis, u);
    auto rim = [&](int j, double along) {
      const double phi = 2 * std::numbers::pi * j / segments;
      return base + axis * along + (u * std::cos(phi) + v * std::sin(phi)) * radius;
    };
    for (int j = 0; j < segments; ++j) {
      const Vec3 a = rim(j, 0), b = rim(j + 1, 0), c = rim(j + 1, length), e = rim(j, length);
      s.triangles.push_back(Triangle::fromVertices(a, b, c));
      s.triangles.push_back(Triangle::fromVertices(a, c, e));
    }
  }
  return s;
}

// Small triangles among slivers, segments, points, edges along the axes, and vertices snapped to
// the boundaries of nested cells (eighths of a top cell of a 4³ grid over the unit cube).
testing::GeneratedScene awkwardTriangles(int n, std::uint64_t seed) {
  testing::GeneratedScene s = testing::randomTriangles(n, 0.02, seed);
  s.name = "awkward-triangles";
  testing::Draw d(seed + 1);
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  auto snap = [](Vec3 p) {
    for (int k = 0; k < 3; ++k) p[k] = std::round(p[k] * 32) / 32;
    return p;
  };
  for (int i = 0; i < n; ++i) {
    const Vec3 a = d.inBox(unit);
    const double extent = d.range(0.005, 0.3);
    const Vec3 b = a + d.direction() * extent, c = a + d.direction() * extent;
    switch (i % 6) {
      case 0:
        s.triangles.push_back(Triangle::fromVertices(a, b, a + (b - a) * 0.6 + d.direction() * (extent * 1e-4)));
        break;  // sliver
      case 1:
        s.triangles.push_back(Triangle::fromVertices(a, b, a + (b - a) * 0.5));
        break;  // segment
      case 2:
        s.triangles.push_back(Triangle::fromVertices(a, a, a));
        break;  // point
      case 3:
        s.triangles.push_back(Triangle::fromVertices(a, {a.x, a.y, a.z + extent}, c));
        break;  // edge along z
      case 4:
        s.triangles.push_back(Triangle::fromVertices(snap(a), snap(b), snap(c)));
        break;  // on cell boundaries
      default:
        s.triangles.push_back(Triangle::fromVertices(a, b, {c.x, a.y, c.z}));
        break;  // edge in a y plane
    }
  }
  return s;
}

TEST(GridNestedLevel, LongThinFacetsGetTheCappedGridsOfTheExactTests) {
  for (double lambda : {2.0, 0.5, 8.0}) {
    const Checked checked = leavesChecked(cylinderFacets(40, 24, 5), {4, 4, 4}, lambda);
    EXPECT_GT(checked.capped, 3u) << "lambda " << lambda;
    EXPECT_GT(checked.nested, checked.capped) << "lambda " << lambda;
    EXPECT_GT(checked.leafRefs, 5000u) << "lambda " << lambda;
  }
}

TEST(GridNestedLevel, AwkwardTrianglesGetTheLeavesOfTheExactTests) {
  for (double lambda : {2.0, 0.5, 8.0}) {
    const Checked checked = leavesChecked(awkwardTriangles(3000, 11), {4, 4, 4}, lambda);
    EXPECT_GT(checked.nested, 20u) << "lambda " << lambda;
    EXPECT_GT(checked.leafRefs, 5000u) << "lambda " << lambda;
  }
}

// Capped and uncapped cells side by side (long facets among small triangles), with spheres, cones
// and huge triangles: whichever way a cell's resolution is found, it is the same.
TEST(GridNestedLevel, MixedScenesGetTheLeavesOfTheExactTests) {
  testing::GeneratedScene mix = cylinderFacets(12, 16, 21);
  for (const Triangle& t : awkwardTriangles(1500, 22).triangles) mix.triangles.push_back(t);
  mix.spheres = testing::randomCones(400, 23).spheres;
  const Checked mixed = leavesChecked(mix, {5, 3, 4}, 2.0);
  EXPECT_GT(mixed.capped, 0u);
  EXPECT_GT(mixed.nested, mixed.capped + 5);
  // Its huge triangles leave the small ones in few top cells.
  EXPECT_GT(leavesChecked(testing::awkwardMix(24), {5, 3, 4}, 2.0).nested, 0u);
  EXPECT_GT(leavesChecked(testing::randomCones(1200, 25), {5, 3, 4}, 2.0).nested, 5u);
}

}  // namespace
}  // namespace raygrid
