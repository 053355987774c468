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
// common memory. A 64-slot open-addressing table serves almost every ray; it is cleared lazily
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
  static constexpr int kSmallBits = 6, kLargeBits = 10;
  static constexpr int kSmallLoad = 40, kLargeLoad = 700;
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
template <class Visitor>
void Grid::walk(const Ray& r, double tmax, Visitor& visit) const {
  if (m_refs.empty() || !(tmax > 0) || !isFinite(r.origin) || !isFinite(r.dir)) return;
  double t0, t1;
  if (!m_bounds.clip(r, 0, tmax, t0, t1)) return;
  const int n[3] = {m_res.nx, m_res.ny, m_res.nz};
  const std::ptrdiff_t stride[3] = {1, std::ptrdiff_t(n[0]), std::ptrdiff_t(n[0]) * n[1]};
  const Vec3 entry = r.at(t0);
  int cell[3], step[3], out[3];
  double tNext[3], invDir[3];
  std::ptrdiff_t linear = 0;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((entry[a] - m_bounds.lo[a]) * m_invCellSize[a]);
    cell[a] = int(std::clamp(f, 0.0, double(n[a] - 1)));
    linear += cell[a] * stride[a];
    const double d = r.dir[a];
    if (d > 0) {
      step[a] = 1;
      out[a] = n[a];
      invDir[a] = 1 / d;
      tNext[a] = (m_bounds.lo[a] + (cell[a] + 1) * m_cellSize[a] - r.origin[a]) * invDir[a];
    } else if (d < 0) {
      step[a] = -1;
      out[a] = -1;
      invDir[a] = 1 / d;
      tNext[a] = (m_bounds.lo[a] + cell[a] * m_cellSize[a] - r.origin[a]) * invDir[a];
    } else {
      // Parallel to this axis (either sign of zero): never crosses its boundaries.
      step[a] = 0;
      out[a] = -2;
      invDir[a] = 0;
      tNext[a] = kInfinity;
    }
  }
  for (;;) {
    const int a = tNext[0] < tNext[1] ? (tNext[0] < tNext[2] ? 0 : 2) : (tNext[1] < tNext[2] ? 1 : 2);
    // t1 is where the ray leaves the grid or ends: the current cell is then the last.
    if (visit(linear, tNext[a]) || step[a] == 0 || tNext[a] >= t1) return;
    cell[a] += step[a];
    if (cell[a] == out[a]) return;
    linear += step[a] * stride[a];
    tNext[a] = (m_bounds.lo[a] + (cell[a] + (step[a] > 0)) * m_cellSize[a] - r.origin[a]) * invDir[a];
  }
}

}  // namespace raygrid
