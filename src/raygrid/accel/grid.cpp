// Grid queries: nearest hit and occlusion over the DDA walk, plus occupancy and memory figures.
#include "raygrid/accel/grid.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "raygrid/accel/grid_traverse.h"
#include "raygrid/accel/grid_triangle_pair.h"

namespace raygrid {

namespace {

// What both queries share: the data they read, their counters and mailbox, and the loop over a
// leaf cell's references. Derived supplies test(ref) for spheres and testPair(a, b) for two
// triangles, each returning true when the walk may stop at once, and mayStop(tExit), asked after
// every cell. A leaf holds its triangles first, an even number of them (grid_leaf_pairs.h: an odd
// run repeats its last triangle), so they go two at a time through the SSE2 test with no scalar
// test and no branch for an odd one out; then its spheres. Only spheres go through the mailbox:
// two triangles are cheaper to test again than to look up (measured: fewer instructions and
// branch misses, faster on every SPD scene tried, the thin facets of rings included), and a
// repeated test cannot change the answer.
template <class Derived>
struct CellVisitor {
  CellVisitor(const Grid::Leaves& l, const Triangle* tr, const Sphere* sp, const Ray& r, double tm)
      : leaves(l),
        triangles(tr),
        spheres(sp),
        ray(r),
        pairRay(r),
        quadRay{{r.origin.x, r.origin.y, r.origin.z}, {r.dir.x, r.dir.y, r.dir.z}},
        tmax(tm) {}

  Grid::Leaves leaves;
  const Triangle* triangles;
  const Sphere* spheres;
  const Ray& ray;
  PairRay pairRay;
  QuadRay quadRay;
  double tmax;
  std::uint64_t cells = 0, tests = 0;
  Mailbox mailbox;

  // Leaf cell `cell`, which the ray leaves at tExit.
  bool leaf(std::uint32_t cell, double tExit) {
    Derived& self = static_cast<Derived&>(*this);
    const std::uint32_t first = leaves.offsets[cell];
    std::uint32_t i = first & gridleaf::kOffsetMask;
    const std::uint32_t end = leaves.offsets[cell + 1] & gridleaf::kOffsetMask;
    if (first & gridleaf::kBlocked) {
      const std::uint32_t block = leaves.refs[i], blocks = leaves.refs[i + 1];
      i += 2;
      for (std::uint32_t b = block; b < block + blocks; ++b, i += 4)
        if (self.testQuad(leaves.quads[b], leaves.refs + i)) return true;
    }
    for (; i < end; i += 2) {
      const std::uint32_t ref = leaves.refs[i];
      if (ref & gridref::kSphereBit) break;
      if (self.testPair(ref, leaves.refs[i + 1])) return true;
    }
    for (; i < end; ++i) {
      const std::uint32_t ref = leaves.refs[i];
      if ((ref & gridref::kMultiCellBit) && !mailbox.firstVisit(ref)) continue;
      if (self.test(ref)) return true;
    }
    return self.mayStop(tExit);
  }
};

// Nearest hit with the brute force's answer on ties: among equal t the smallest reference key
// (triangles before spheres, each by index) wins, as in a loop that accepts only t < best.
// The order of the tests does not change the answer, so spheres go at once and triangles in
// pairs, and a primitive tested twice changes nothing.
struct NearestVisitor : CellVisitor<NearestVisitor> {
  NearestVisitor(const Grid::Leaves& l, const Triangle* tr, const Sphere* sp, const Ray& r, double tm)
      : CellVisitor(l, tr, sp, r, tm), limit(tm) {}

  double limit;  // exclusive bound for candidates: tmax, then just above the best t
  bool found = false;
  Hit best;
  std::uint32_t bestKey = 0;

  void accept(double t, std::uint32_t key, PrimRef prim, double u, double v) {
    // t < limit means t <= best.t; equal t goes to the smaller key.
    if (found && t == best.t && key > bestKey) return;
    found = true;
    best = Hit{t, prim, u, v};
    bestKey = key;
    // nextafter(t, +inf) for the positive, finite t of a hit, without the library call.
    limit = std::bit_cast<double>(std::bit_cast<std::uint64_t>(t) + 1);
  }

  bool test(std::uint32_t ref) {
    ++tests;
    const std::uint32_t index = ref & gridref::kIndexMask;
    double t, u, v;
    if (ref & gridref::kSphereBit) {
      if (intersectSphere(spheres[index], ray, 0, limit, t))
        accept(t, gridref::key(ref), {PrimKind::Sphere, index}, 0, 0);
    } else if (intersectTriangle(triangles[index], ray, 0, limit, t, u, v)) {
      accept(t, gridref::key(ref), {PrimKind::Triangle, index}, u, v);
    }
    return false;  // a nearer hit may lie further on in the cell
  }

  // Both in one go; the result is the same as testing a then b, since b is checked against
  // the limit a may have lowered.
  bool testPair(std::uint32_t a, std::uint32_t b) {
    tests += 2;
    double t[2], u[2], v[2];
    const std::uint32_t ia = a & gridref::kIndexMask, ib = b & gridref::kIndexMask;
    const int mask = intersectTrianglePair(triangles[ia], triangles[ib], pairRay, limit, t, u, v);
    if (mask & 1) accept(t[0], gridref::key(a), {PrimKind::Triangle, ia}, u[0], v[0]);
    if ((mask & 2) && t[1] < limit) accept(t[1], gridref::key(b), {PrimKind::Triangle, ib}, u[1], v[1]);
    return false;
  }

  // Four triangles of a block, refs their references: the same as testing them one by one.
  bool testQuad(const TriangleQuad& q, const std::uint32_t* refs) {
    tests += 4;
    double t[4], u[4], v[4];
    const int mask = intersectTriangleQuadAvx(q, quadRay, limit, t, u, v);
    for (int k = 0; k < 4; ++k)
      if ((mask >> k & 1) && t[k] < limit)
        accept(t[k], gridref::key(refs[k]), {PrimKind::Triangle, refs[k] & gridref::kIndexMask}, u[k], v[k]);
    return false;
  }

  // Every primitive that could be hit before tExit overlaps a cell visited so far (or is an
  // outlier, all tested before the walk).
  bool mayStop(double tExit) const { return (found ? best.t : tmax) <= tExit; }
};

// Any hit in (0, tmax): the first one ends the query.
struct AnyVisitor : CellVisitor<AnyVisitor> {
  using CellVisitor::CellVisitor;

  bool hit = false;

  bool test(std::uint32_t ref) {
    ++tests;
    const std::uint32_t index = ref & gridref::kIndexMask;
    double t, u, v;
    hit = (ref & gridref::kSphereBit) ? intersectSphere(spheres[index], ray, 0, tmax, t)
                                      : intersectTriangle(triangles[index], ray, 0, tmax, t, u, v);
    return hit;
  }

  bool testPair(std::uint32_t a, std::uint32_t b) {
    tests += 2;
    double t[2], u[2], v[2];
    hit = intersectTrianglePair(triangles[a & gridref::kIndexMask], triangles[b & gridref::kIndexMask], pairRay, tmax,
                                t, u, v) != 0;
    return hit;
  }

  bool testQuad(const TriangleQuad& q, const std::uint32_t*) {
    tests += 4;
    double t[4], u[4], v[4];
    hit = intersectTriangleQuadAvx(q, quadRay, tmax, t, u, v) != 0;
    return hit;
  }

  bool mayStop(double tExit) const { return tmax <= tExit; }
};

}  // namespace

std::optional<Hit> Grid::intersect(const Ray& r, double tmax, TraversalStats* stats) const {
  NearestVisitor visit(leafView(), m_triangles.data(), m_spheres.data(), r, tmax);
  if (!(tmax > 0) || !isFinite(r.origin) || !isFinite(r.dir)) return std::nullopt;
  for (std::uint32_t ref : m_outliers) visit.test(ref);
  walk(r, tmax, visit);
  if (stats) {
    stats->cellsVisited += visit.cells;
    stats->primTests += visit.tests;
  }
  if (!visit.found) return std::nullopt;
  return visit.best;
}

bool Grid::occluded(const Ray& r, double tmax, TraversalStats* stats) const {
  AnyVisitor visit(leafView(), m_triangles.data(), m_spheres.data(), r, tmax);
  if (!(tmax > 0) || !isFinite(r.origin) || !isFinite(r.dir)) return false;
  for (std::uint32_t ref : m_outliers)
    if (visit.test(ref)) break;
  if (!visit.hit) walk(r, tmax, visit);
  if (stats) {
    stats->cellsVisited += visit.cells;
    stats->primTests += visit.tests;
  }
  return visit.hit;
}

std::size_t Grid::memoryBytes() const {
  return m_distance.size() + m_top.size() * sizeof(GridTopCell) +
         (m_leafOffsets.size() + m_leafRefs.size() + m_outliers.size()) * sizeof(std::uint32_t) +
         m_quads.size() * sizeof(TriangleQuad);
}

GridStats Grid::occupancy() const {
  GridStats s;
  s.cells = cellCount();
  s.totalRefs = m_topRefs;
  s.maxRefsPerCell = m_maxTopRefs;
  s.multiCellPrims = m_multiCellPrims;
  s.outliers = m_outliers.size();
  s.nestedGrids = m_nestedGrids;
  if (m_topRefs > 0)
    s.nonEmptyCells = std::size_t(std::count(m_distance.begin(), m_distance.begin() + std::ptrdiff_t(s.cells), 0));
  s.leafCells = m_leafOffsets.empty() ? 0 : m_leafOffsets.size() - 1;
  s.leafRefs = m_leafRefs.size() - 2 * m_blockedLeaves;
  for (std::size_t l = 0; l < s.leafCells; ++l) {
    const auto [begin, end] = leafRefRange(l);
    s.maxRefsPerLeaf = std::max<std::size_t>(s.maxRefsPerLeaf, end - begin);
  }
  s.leafBlocks = m_quads.size();
  s.leafBlockBytes = m_quads.size() * sizeof(TriangleQuad);
  s.minTrianglesPerBlockedLeaf = m_minBlockedLeafTriangles;
  s.meanRefsPerCell = s.cells ? double(s.totalRefs) / double(s.cells) : 0;
  s.meanRefsPerNonEmptyCell = s.nonEmptyCells ? double(s.totalRefs) / double(s.nonEmptyCells) : 0;
  return s;
}

int Grid::emptyDistance(int x, int y, int z, int octant) const {
  if (m_distance.empty() || x < 0 || y < 0 || z < 0 || x >= m_res.nx || y >= m_res.ny || z >= m_res.nz) return 255;
  return m_distance[std::size_t(octant & 7) * cellCount() + topIndex(x, y, z)];
}

std::pair<std::uint32_t, std::uint32_t> Grid::leafRefRange(std::size_t leaf) const {
  const std::uint32_t first = m_leafOffsets[leaf];
  const std::uint32_t begin = (first & gridleaf::kOffsetMask) + (first & gridleaf::kBlocked ? 2 : 0);
  return {begin, m_leafOffsets[leaf + 1] & gridleaf::kOffsetMask};
}

GridResolution Grid::nestedResolution(int x, int y, int z) const {
  if (m_top.empty() || x < 0 || y < 0 || z < 0 || x >= m_res.nx || y >= m_res.ny || z >= m_res.nz) return {};
  const GridTopCell& tc = m_top[topIndex(x, y, z)];
  return {tc.n[0], tc.n[1], tc.n[2]};
}

std::vector<std::uint32_t> Grid::cell(int x, int y, int z) const {
  const GridResolution n = nestedResolution(x, y, z);
  std::vector<std::uint32_t> keys;
  if (n.nx == 0) return keys;
  const std::uint32_t first = m_top[topIndex(x, y, z)].firstLeaf;
  const std::uint32_t leaves = std::uint32_t(n.nx * n.ny * n.nz);
  for (std::uint32_t l = first; l < first + leaves; ++l) {
    const auto [begin, end] = leafRefRange(l);
    for (std::uint32_t i = begin; i < end; ++i) keys.push_back(gridref::key(m_leafRefs[i]));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

}  // namespace raygrid
