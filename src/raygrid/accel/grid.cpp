// Grid queries: nearest hit and occlusion over the DDA walk, plus occupancy and memory figures.
#include "raygrid/accel/grid.h"

#include <algorithm>
#include <cmath>

#include "raygrid/accel/grid_traverse.h"
#include "raygrid/accel/grid_triangle_pair.h"

namespace raygrid {

namespace {

inline bool isOccupied(const std::uint64_t* bits, std::ptrdiff_t cell) {
  return (bits[std::size_t(cell) >> 6] >> (std::size_t(cell) & 63)) & 1;
}

// What both queries share: the data they read, their counters and mailbox, and the loop over a
// cell's references, which pairs triangles for the SSE2 test. Derived supplies test(ref) and
// testPair(a, b), each returning true when the walk may stop at once, and mayStop(tExit), asked
// after every cell.
template <class Derived>
struct CellVisitor {
  CellVisitor(const std::uint64_t* oc, const std::uint32_t* o, const std::uint32_t* rf, const Triangle* tr,
              const Sphere* sp, const Ray& r, double tm)
      : occupied(oc), offsets(o), refs(rf), triangles(tr), spheres(sp), ray(r), pairRay(r), tmax(tm) {}

  const std::uint64_t* occupied;
  const std::uint32_t* offsets;
  const std::uint32_t* refs;
  const Triangle* triangles;
  const Sphere* spheres;
  const Ray& ray;
  PairRay pairRay;
  double tmax;
  std::uint64_t cells = 0, tests = 0;
  Mailbox mailbox;

  bool operator()(std::ptrdiff_t cell, double tExit) {
    Derived& self = static_cast<Derived&>(*this);
    ++cells;
    if (isOccupied(occupied, cell)) {
      std::uint32_t waiting = 0;
      bool haveWaiting = false;
      for (std::uint32_t i = offsets[cell], end = offsets[cell + 1]; i < end; ++i) {
        const std::uint32_t ref = refs[i];
        if ((ref & gridref::kMultiCellBit) && !mailbox.firstVisit(ref)) continue;
        if (ref & gridref::kSphereBit) {
          if (self.test(ref)) return true;
        } else if (haveWaiting) {
          if (self.testPair(waiting, ref)) return true;
          haveWaiting = false;
        } else {
          waiting = ref;
          haveWaiting = true;
        }
      }
      if (haveWaiting && self.test(waiting)) return true;
    }
    return self.mayStop(tExit);
  }
};

// Nearest hit with the brute force's answer on ties: among equal t the smallest reference key
// (triangles before spheres, each by index) wins, as in a loop that accepts only t < best.
// The order of the tests does not change the answer, so spheres go at once and triangles in pairs.
struct NearestVisitor : CellVisitor<NearestVisitor> {
  NearestVisitor(const std::uint64_t* oc, const std::uint32_t* o, const std::uint32_t* rf, const Triangle* tr,
                 const Sphere* sp, const Ray& r, double tm)
      : CellVisitor(oc, o, rf, tr, sp, r, tm), limit(tm) {}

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
    limit = std::nextafter(t, kInfinity);
  }

  bool test(std::uint32_t ref) {
    ++tests;
    const std::uint32_t index = ref & gridref::kIndexMask;
    double t, u, v;
    if (ref & gridref::kSphereBit) {
      if (intersectSphere(spheres[index], ray, 0, limit, t)) accept(t, gridref::key(ref), {PrimKind::Sphere, index}, 0, 0);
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

  bool mayStop(double tExit) const { return tmax <= tExit; }
};

}  // namespace

std::optional<Hit> Grid::intersect(const Ray& r, double tmax, TraversalStats* stats) const {
  NearestVisitor visit(m_occupied.data(), m_offsets.data(), m_refs.data(), m_triangles.data(), m_spheres.data(), r,
                       tmax);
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
  AnyVisitor visit(m_occupied.data(), m_offsets.data(), m_refs.data(), m_triangles.data(), m_spheres.data(), r, tmax);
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
  return (m_offsets.size() + m_refs.size() + m_outliers.size()) * sizeof(std::uint32_t) +
         m_occupied.size() * sizeof(std::uint64_t);
}

GridStats Grid::occupancy() const {
  GridStats s;
  s.cells = cellCount();
  s.totalRefs = m_refs.size();
  s.multiCellPrims = m_multiCellPrims;
  s.outliers = m_outliers.size();
  if (m_offsets.size() < 2) return s;
  for (std::size_t c = 0; c + 1 < m_offsets.size(); ++c) {
    const std::size_t n = m_offsets[c + 1] - m_offsets[c];
    s.nonEmptyCells += n > 0;
    s.maxRefsPerCell = std::max(s.maxRefsPerCell, n);
  }
  s.meanRefsPerCell = s.cells ? double(s.totalRefs) / double(s.cells) : 0;
  s.meanRefsPerNonEmptyCell = s.nonEmptyCells ? double(s.totalRefs) / double(s.nonEmptyCells) : 0;
  return s;
}

std::span<const std::uint32_t> Grid::cell(int x, int y, int z) const {
  if (m_offsets.size() < 2 || x < 0 || y < 0 || z < 0 || x >= m_res.nx || y >= m_res.ny || z >= m_res.nz) return {};
  const std::size_t c = (std::size_t(z) * m_res.ny + std::size_t(y)) * m_res.nx + std::size_t(x);
  if (c + 1 >= m_offsets.size()) return {};
  return std::span<const std::uint32_t>(m_refs).subspan(m_offsets[c], m_offsets[c + 1] - m_offsets[c]);
}

}  // namespace raygrid
