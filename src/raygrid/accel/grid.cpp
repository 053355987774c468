// Grid queries: nearest hit and occlusion over the DDA walk, plus occupancy and memory figures.
#include "raygrid/accel/grid.h"

#include <algorithm>
#include <cmath>

#include "raygrid/accel/grid_traverse.h"

namespace raygrid {

namespace {

inline bool isOccupied(const std::uint64_t* bits, std::ptrdiff_t cell) {
  return (bits[std::size_t(cell) >> 6] >> (std::size_t(cell) & 63)) & 1;
}

// Nearest hit with the brute force's answer on ties: among equal t the smallest reference key
// (triangles before spheres, each by index) wins, as in a loop that accepts only t < best.
struct NearestVisitor {
  NearestVisitor(const std::uint64_t* oc, const std::uint32_t* o, const std::uint32_t* rf, const Triangle* tr,
                 const Sphere* sp, const Ray& r, double tm)
      : occupied(oc), offsets(o), refs(rf), triangles(tr), spheres(sp), ray(r), tmax(tm), limit(tm) {}

  const std::uint64_t* occupied;
  const std::uint32_t* offsets;
  const std::uint32_t* refs;
  const Triangle* triangles;
  const Sphere* spheres;
  const Ray& ray;
  double tmax;
  double limit;  // exclusive bound for candidates: tmax, then just above the best t
  bool found = false;
  Hit best;
  std::uint32_t bestKey = 0;
  std::uint64_t cells = 0, tests = 0;
  Mailbox mailbox;

  void accept(double t, std::uint32_t key, PrimRef prim, double u, double v) {
    // t < limit means t <= best.t; equal t goes to the smaller key.
    if (found && t == best.t && key > bestKey) return;
    found = true;
    best = Hit{t, prim, u, v};
    bestKey = key;
    limit = std::nextafter(t, kInfinity);
  }

  void test(std::uint32_t ref) {
    ++tests;
    const std::uint32_t index = ref & gridref::kIndexMask;
    double t, u, v;
    if (ref & gridref::kSphereBit) {
      if (intersectSphere(spheres[index], ray, 0, limit, t)) accept(t, gridref::key(ref), {PrimKind::Sphere, index}, 0, 0);
    } else if (intersectTriangle(triangles[index], ray, 0, limit, t, u, v)) {
      accept(t, gridref::key(ref), {PrimKind::Triangle, index}, u, v);
    }
  }

  bool operator()(std::ptrdiff_t cell, double tExit) {
    ++cells;
    if (isOccupied(occupied, cell))
      for (std::uint32_t i = offsets[cell], end = offsets[cell + 1]; i < end; ++i) {
        const std::uint32_t ref = refs[i];
        if ((ref & gridref::kMultiCellBit) && !mailbox.firstVisit(ref)) continue;
        test(ref);
      }
    // Every primitive that could be hit before tExit overlaps a cell visited so far (or is an
    // outlier, all tested before the walk).
    return (found ? best.t : tmax) <= tExit;
  }
};

struct AnyVisitor {
  AnyVisitor(const std::uint64_t* oc, const std::uint32_t* o, const std::uint32_t* rf, const Triangle* tr,
             const Sphere* sp, const Ray& r, double tm)
      : occupied(oc), offsets(o), refs(rf), triangles(tr), spheres(sp), ray(r), tmax(tm) {}

  const std::uint64_t* occupied;
  const std::uint32_t* offsets;
  const std::uint32_t* refs;
  const Triangle* triangles;
  const Sphere* spheres;
  const Ray& ray;
  double tmax;
  bool hit = false;
  std::uint64_t cells = 0, tests = 0;
  Mailbox mailbox;

  bool test(std::uint32_t ref) {
    ++tests;
    const std::uint32_t index = ref & gridref::kIndexMask;
    double t, u, v;
    hit = (ref & gridref::kSphereBit) ? intersectSphere(spheres[index], ray, 0, tmax, t)
                                      : intersectTriangle(triangles[index], ray, 0, tmax, t, u, v);
    return hit;
  }

  bool operator()(std::ptrdiff_t cell, double tExit) {
    ++cells;
    if (isOccupied(occupied, cell))
      for (std::uint32_t i = offsets[cell], end = offsets[cell + 1]; i < end; ++i) {
        const std::uint32_t ref = refs[i];
        if ((ref & gridref::kMultiCellBit) && !mailbox.firstVisit(ref)) continue;
        if (test(ref)) return true;
      }
    return tmax <= tExit;
  }
};

}  // namespace

std::optional<Hit> Grid::intersect(const Ray& r, double tmax, TraversalStats* stats) const {
  NearestVisitor visit(m_occupied.data(), m_offsets.data(), m_refs.data(), m_triangles.data(), m_spheres.data(), r, tmax);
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
