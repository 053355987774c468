// The grid's 3D-DDA walk (Amanatides & Woo 1987) and the per-ray mailbox, shared by intersect
// and occluded. Private to the accel layer: included by grid.cpp and the grid tests only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "raygrid/accel/grid.h"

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

// Visits the cells the ray crosses in order, from its entry into the grid (or its origin)
// until the visitor returns true or the ray leaves the grid. visit(cell, tExit) gets the
// linear cell index and the ray parameter at which the ray leaves that cell; the visitor
// decides when to stop (tExit >= tmax, or its nearest hit lies before tExit).
//
// Boundaries are recomputed from the origin at every step rather than accumulated, so their
// error stays at a few ulps however many cells are crossed; the cells' overlap margin (see
// grid_build.cpp) is what makes that error harmless.
//
// Written for speed (this loop is most of a ray's time): the per-axis state lives in plain
// scalars, one copy of the stepping code per axis, so that nothing is indexed by a run-time
// axis and the compiler keeps the loop in registers. The box clip shares the reciprocals.
template <class Visitor>
void Grid::walk(const Ray& r, double tmax, Visitor& visit) const {
  if (m_refs.empty() || !(tmax > 0) || !isFinite(r.origin) || !isFinite(r.dir)) return;
  const double inv[3] = {1.0 / r.dir.x, 1.0 / r.dir.y, 1.0 / r.dir.z};
  const double org[3] = {r.origin.x, r.origin.y, r.origin.z};
  const double lo[3] = {m_bounds.lo.x, m_bounds.lo.y, m_bounds.lo.z};
  const double hi[3] = {m_bounds.hi.x, m_bounds.hi.y, m_bounds.hi.z};
  // The slab clip of Box::clip with the same arithmetic (the same reciprocal, the same NaN rule).
  double t0 = 0, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    double tn = (lo[a] - org[a]) * inv[a];
    double tf = (hi[a] - org[a]) * inv[a];
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return;
  }
  const double dir[3] = {r.dir.x, r.dir.y, r.dir.z};
  const double cs[3] = {m_cellSize.x, m_cellSize.y, m_cellSize.z};
  const double ics[3] = {m_invCellSize.x, m_invCellSize.y, m_invCellSize.z};
  const int n[3] = {m_res.nx, m_res.ny, m_res.nz};
  const std::ptrdiff_t stride[3] = {1, std::ptrdiff_t(n[0]), std::ptrdiff_t(n[0]) * n[1]};
  const double entry[3] = {org[0] + dir[0] * t0, org[1] + dir[1] * t0, org[2] + dir[2] * t0};
  int cell[3], step[3], out[3];
  double tNext[3], invDir[3];
  std::ptrdiff_t linear = 0, delta[3];
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((entry[a] - lo[a]) * ics[a]);
    cell[a] = int(std::clamp(f, 0.0, double(n[a] - 1)));
    linear += cell[a] * stride[a];
    const double d = dir[a];
    if (d > 0) {
      step[a] = 1;
      out[a] = n[a];
      invDir[a] = inv[a];
      tNext[a] = (lo[a] + (cell[a] + 1) * cs[a] - org[a]) * invDir[a];
    } else if (d < 0) {
      step[a] = -1;
      out[a] = -1;
      invDir[a] = inv[a];
      tNext[a] = (lo[a] + cell[a] * cs[a] - org[a]) * invDir[a];
    } else {
      // Parallel to this axis (either sign of zero): never crosses its boundaries.
      step[a] = 0;
      out[a] = -2;
      invDir[a] = 0;
      tNext[a] = kInfinity;
    }
    delta[a] = step[a] * stride[a];
  }
  double tx = tNext[0], ty = tNext[1], tz = tNext[2];
  int cx = cell[0], cy = cell[1], cz = cell[2];
  // Boundary k of an axis is crossed at (lo + k·cs − origin)·invDir; `up` is 1 when stepping
  // towards +, so that the next boundary is the cell's upper one.
  const int upx = step[0] > 0, upy = step[1] > 0, upz = step[2] > 0;
  for (;;) {
    // The same choice as tNext's argmin with ties going to the later axis. One call site for
    // the visitor, so that the compiler inlines it.
    const int a = tx < ty ? (tx < tz ? 0 : 2) : (ty < tz ? 1 : 2);
    const double tExit = a == 0 ? tx : (a == 1 ? ty : tz);
    // t1 is where the ray leaves the grid or ends: the current cell is then the last. An
    // infinite exit means no axis is ever crossed (a zero direction).
    if (visit(linear, tExit) || tExit >= t1 || tExit == kInfinity) return;
    if (a == 0) {
      cx += step[0];
      if (cx == out[0]) return;
      linear += delta[0];
      tx = (lo[0] + (cx + upx) * cs[0] - org[0]) * invDir[0];
    } else if (a == 1) {
      cy += step[1];
      if (cy == out[1]) return;
      linear += delta[1];
      ty = (lo[1] + (cy + upy) * cs[1] - org[1]) * invDir[1];
    } else {
      cz += step[2];
      if (cz == out[2]) return;
      linear += delta[2];
      tz = (lo[2] + (cz + upz) * cs[2] - org[2]) * invDir[2];
    }
  }
}

}  // namespace raygrid
