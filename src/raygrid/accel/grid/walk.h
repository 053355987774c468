// The grid's 3D-DDA walk (Amanatides & Woo 1987) at both levels and the per-ray mailbox, shared
// by intersect and occluded. Private to the accel layer: included by grid.cpp and the grid tests only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "raygrid/accel/grid/build_distances.h"
#include "raygrid/accel/grid/grid.h"

namespace raygrid {

// Remembers which multi-cell primitives this ray has tested, so none is tested twice. It lives
// on the caller's stack: no shared per-primitive stamps, so concurrent rays never write to
// common memory. A 32-slot open-addressing table serves almost every ray; it is cleared lazily
// on first use (most rays meet no multi-cell primitive at all) and grows once into 1024 slots.
// A ray that meets more than kLargeLoad distinct multi-cell primitives starts the large table
// afresh: such a primitive may then be tested a second time, which is still correct.
class Mailbox {
 public:
  // User-provided on purpose: "= default" would make value-initialization zero the tables on
  // every ray, which is the cost the lazy clearing avoids.
  Mailbox() {}

  // True the first time `ref` is offered on this ray.
  bool firstVisit(std::uint32_t ref) {
    if (m_state == State::Unused) {
      std::fill(std::begin(m_small), std::end(m_small), kEmpty);
      m_state = State::Small;
    }
    if (m_state == State::Small) {
      if (!insert(m_small, kSmallBits, ref)) return false;
      if (++m_count > kSmallLoad) grow();
      return true;
    }
    if (!insert(m_large, kLargeBits, ref)) return false;
    if (++m_count > kLargeLoad) {
      std::fill(std::begin(m_large), std::end(m_large), kEmpty);
      m_count = 0;
    }
    return true;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xffffffffu;  // no reference has all bits set
  static constexpr int kSmallBits = 5, kLargeBits = 10;
  static constexpr int kSmallLoad = 20, kLargeLoad = 700;
  enum class State : std::uint8_t { Unused, Small, Large };

  static bool insert(std::uint32_t* table, int bits, std::uint32_t ref) {
    const std::uint32_t mask = (1u << bits) - 1;
    std::uint32_t h = (ref * 0x9E3779B1u) >> (32 - bits);  // Fibonacci hashing: indices are dense
    for (;;) {
      if (table[h] == ref) return false;
      if (table[h] == kEmpty) {
        table[h] = ref;
        return true;
      }
      h = (h + 1) & mask;
    }
  }
  void grow() {
    std::fill(std::begin(m_large), std::end(m_large), kEmpty);
    for (std::uint32_t ref : m_small)
      if (ref != kEmpty) insert(m_large, kLargeBits, ref);
    m_state = State::Large;
  }

  State m_state = State::Unused;
  int m_count = 0;
  std::uint32_t m_small[1 << kSmallBits];
  std::uint32_t m_large[1 << kLargeBits];
};

// One level of the grid as the walk sees it: the top grid, or the nested grid of one top cell.
struct WalkLevel {
  double lo[3], cs[3], ics[3];  // origin, cell size and its reciprocal per axis
  int n[3];                     // cells per axis
};

// Visits the cells of `g` that the ray crosses between t0 and t1, in order, until the visitor
// returns true (then so does the walk) or the ray leaves the level or reaches t1. The caller
// has clipped [t0, t1] to the level's box; the first cell is the one holding the point at t0,
// clamped into the level, so a walk always visits at least one cell. visit(cell, x, y, z,
// tEnter, tExit) gets the linear cell index, the cell's coordinates and the ray parameters at
// which the ray enters and leaves it; the visitor decides when to stop (tExit >= tmax, or its
// nearest hit lies before tExit).
//
// With kSkipEmpty, `distance` holds per cell the Chebyshev distance in cells to the nearest
// occupied cell ahead of it in the ray's octant (0 for an occupied one; build_distances.h): from a
// cell at distance d the ray may leap to where it leaves the empty cube of cells from this one to
// d − 1 further along each axis, asking visit.skip(tLeap) instead of visiting the cells in
// between, and the walk starts afresh there ("proximity clouds", Cohen & Sheffer 1994, with one
// field per octant so that what lies behind the ray does not shorten its leaps). A leap must move
// t forwards, so rounding can never make the walk loop.
//
// Boundaries are computed afresh at every step (base + k·delta) rather than accumulated, so
// their error stays at a few ulps however many cells are crossed; the cells' overlap margin (see
// build.cpp) is what makes that error harmless, at both levels.
//
// Written for speed (this loop is most of a ray's time): the per-axis state lives in plain
// scalars, one copy of the stepping code per axis, so that nothing is indexed by a run-time
// axis and the compiler keeps the loop in registers. (A branch-free choice of the axis, with
// the state indexed by it, measured faster for incoherent secondary rays but slower for primary
// and shadow rays, whose steps the branch predictor follows: docs/performance.md, "Levers tried".)
template <bool kSkipEmpty, class Visitor>
bool walkCells(const WalkLevel& g, const std::uint8_t* distance, const double org[3], const double dir[3],
               const double inv[3], double t0, double t1, Visitor& visit) {
  const std::ptrdiff_t sy = g.n[0], sz = std::ptrdiff_t(g.n[0]) * g.n[1];
  // Per axis: the step (0 when the ray is parallel to the axis, which then never crosses its
  // boundaries), the index past the last cell, and `up`, 1 when stepping towards +, so that the
  // next boundary is the cell's upper one. Boundary k is crossed at t = base + k·delta, with
  // base = (lo − origin)·inv and delta = cs·inv: the same cancellation as (lo + k·cs − origin)·inv,
  // in two operations instead of four. A parallel axis gets base = ∞, delta = 0.
  const int stx = dir[0] > 0 ? 1 : (dir[0] < 0 ? -1 : 0);
  const int sty = dir[1] > 0 ? 1 : (dir[1] < 0 ? -1 : 0);
  const int stz = dir[2] > 0 ? 1 : (dir[2] < 0 ? -1 : 0);
  const int outx = stx > 0 ? g.n[0] : (stx < 0 ? -1 : -2);
  const int outy = sty > 0 ? g.n[1] : (sty < 0 ? -1 : -2);
  const int outz = stz > 0 ? g.n[2] : (stz < 0 ? -1 : -2);
  const int upx = stx > 0, upy = sty > 0, upz = stz > 0;
  const double bx = stx ? (g.lo[0] - org[0]) * inv[0] : kInfinity, dx = stx ? g.cs[0] * inv[0] : 0;
  const double by = sty ? (g.lo[1] - org[1]) * inv[1] : kInfinity, dy = sty ? g.cs[1] * inv[1] : 0;
  const double bz = stz ? (g.lo[2] - org[2]) * inv[2] : kInfinity, dz = stz ? g.cs[2] * inv[2] : 0;
  int cx, cy, cz;
  double tx, ty, tz;
  std::ptrdiff_t linear;
  // Clamped first, then truncated: the same as floor then clamp, without a call to floor (which
  // baseline x86-64 has no instruction for).
  auto cellAt = [&](double t, int a) {
    return int(std::clamp((org[a] + dir[a] * t - g.lo[a]) * g.ics[a], 0.0, double(g.n[a] - 1)));
  };
  auto enter = [&](double t) {
    cx = cellAt(t, 0);
    cy = cellAt(t, 1);
    cz = cellAt(t, 2);
    linear = cx + cy * sy + cz * sz;
    tx = bx + (cx + upx) * dx;
    ty = by + (cy + upy) * dy;
    tz = bz + (cz + upz) * dz;
  };
  enter(t0);
  double tEnter = t0;
  for (;;) {
    if constexpr (kSkipEmpty) {
      const int d = distance[linear];
      if (d > 1) {
        // Where the ray leaves the cube of cells within d − 1 of this one.
        const double lx = bx + (stx > 0 ? cx + d : cx - d + 1) * dx;
        const double ly = by + (sty > 0 ? cy + d : cy - d + 1) * dy;
        const double lz = bz + (stz > 0 ? cz + d : cz - d + 1) * dz;
        const double leap = std::min(lx, std::min(ly, lz));
        if (leap > tEnter) {
          if (visit.skip(leap)) return true;
          if (leap >= t1 || leap == kInfinity) return false;
          enter(leap);
          tEnter = leap;
          continue;
        }
      }
    }
    // The same choice as the argmin of the exits with ties going to the later axis. One call
    // site for the visitor, so that the compiler inlines it.
    const int a = tx < ty ? (tx < tz ? 0 : 2) : (ty < tz ? 1 : 2);
    const double tExit = a == 0 ? tx : (a == 1 ? ty : tz);
    if (visit(linear, cx, cy, cz, tEnter, tExit)) return true;
    // t1 is where the ray leaves the level or ends: the current cell is then the last. An
    // infinite exit means no axis is ever crossed (a zero direction).
    if (tExit >= t1 || tExit == kInfinity) return false;
    tEnter = tExit;
    if (a == 0) {
      cx += stx;
      if (cx == outx) return false;
      linear += stx;
      tx = bx + (cx + upx) * dx;
    } else if (a == 1) {
      cy += sty;
      if (cy == outy) return false;
      linear += sty * sy;
      ty = by + (cy + upy) * dy;
    } else {
      cz += stz;
      if (cz == outz) return false;
      linear += stz * sz;
      tz = bz + (cz + upz) * dz;
    }
  }
}

// The walk over the top level: the slab clip of Box::clip with the same arithmetic (the same
// reciprocal, the same NaN rule), then the cells from the ray's entry to its exit or tmax.
// intersect and occluded, its only callers, have already turned away a tmax that is not
// positive and a ray that is not finite. Forced inline: GCC does not inline it into both callers
// by itself, and the single rays then pay for the call (docs/performance.md, "Levers tried").
template <class Visitor>
[[gnu::always_inline]] inline void Grid::walk(const Ray& r, double tmax, Visitor& visit) const {
  if (m_topRefs == 0) return;
  const double inv[3] = {1.0 / r.dir.x, 1.0 / r.dir.y, 1.0 / r.dir.z};
  const double org[3] = {r.origin.x, r.origin.y, r.origin.z};
  const double dir[3] = {r.dir.x, r.dir.y, r.dir.z};
  const double lo[3] = {m_bounds.lo.x, m_bounds.lo.y, m_bounds.lo.z};
  const double hi[3] = {m_bounds.hi.x, m_bounds.hi.y, m_bounds.hi.z};
  double t0 = 0, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    double tn = (lo[a] - org[a]) * inv[a];
    double tf = (hi[a] - org[a]) * inv[a];
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return;
  }
  const WalkLevel top{{lo[0], lo[1], lo[2]},
                      {m_cellSize.x, m_cellSize.y, m_cellSize.z},
                      {m_invCellSize.x, m_invCellSize.y, m_invCellSize.z},
                      {m_res.nx, m_res.ny, m_res.nz}};
  // A top cell with a nested grid: the same walk inside it, from where the ray enters the
  // cell to where it leaves.
  struct TopVisitor {
    Visitor& visit;
    const Grid& grid;
    const WalkLevel& top;
    const std::uint8_t* distance;
    const double* org;
    const double* dir;
    const double* inv;
    bool skip(double tLeap) {
      ++visit.cells;
      return visit.mayStop(tLeap);
    }
    bool operator()(std::ptrdiff_t c, int x, int y, int z, double tEnter, double tExit) {
      ++visit.cells;
      if (distance[c] != 0) return visit.mayStop(tExit);
      const GridTopCell tc = grid.m_top[std::size_t(c)];
      const int k[3] = {x, y, z};
      double cellLo[3];
      for (int a = 0; a < 3; ++a) cellLo[a] = top.lo[a] + k[a] * top.cs[a];
      // The part of [tEnter, tExit] inside the box of the cell's primitives. A NaN (a ray in the
      // plane of a face, parallel to it) fails its comparison and leaves the bound as it was.
      double t0 = tEnter, t1 = tExit;
      for (int a = 0; a < 3; ++a) {
        const double frameLo = cellLo[a] - grid.m_boxFrameGrowth[a];
        const double lo = frameLo + tc.box[a] * grid.m_boxStep[a];
        const double hi = frameLo + tc.box[3 + a] * grid.m_boxStep[a];
        const double tLo = (lo - org[a]) * inv[a], tHi = (hi - org[a]) * inv[a];
        const double tNear = inv[a] >= 0 ? tLo : tHi, tFar = inv[a] >= 0 ? tHi : tLo;
        if (tNear > t0) t0 = tNear;
        if (tFar < t1) t1 = tFar;
      }
      if (t0 > t1) return visit.mayStop(tExit);
      if (tc.n[0] == 1 && tc.n[1] == 1 && tc.n[2] == 1) return visit.leaf(tc.firstLeaf, tExit);
      WalkLevel nested;
      for (int a = 0; a < 3; ++a) {
        nested.lo[a] = cellLo[a];
        nested.cs[a] = top.cs[a] / tc.n[a];
        nested.ics[a] = tc.n[a] * top.ics[a];
        nested.n[a] = tc.n[a];
      }
      auto leafCell = [&](std::ptrdiff_t l, int, int, int, double, double tLeafExit) {
        ++visit.cells;
        return visit.leaf(tc.firstLeaf + std::uint32_t(l), tLeafExit);
      };
      return walkCells<false>(nested, nullptr, org, dir, inv, t0, t1, leafCell) || visit.mayStop(tExit);
    }
  };
  const std::uint8_t* distance = m_distance.data() + std::size_t(directionOctant(dir[0], dir[1], dir[2])) * cellCount();
  TopVisitor topVisitor{visit, *this, top, distance, org, dir, inv};
  walkCells<true>(top, distance, org, dir, inv, t0, t1, topVisitor);
}

}  // namespace raygrid
