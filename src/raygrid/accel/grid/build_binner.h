// Maps primitives to the grid cells they overlap, exactly (separating axes, sphere distance) and
// with a safety margin. Private to the accel layer: the top level's and the nested level's builds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "raygrid/accel/grid/build_overlap.h"
#include "raygrid/accel/grid/grid.h"

namespace raygrid {

inline double maxAbs(const Vec3& v) { return maxComponent(vabs(v)); }

// The box whose x and y bounds are lo's and hi's lanes, its z bounds loZ's and hiZ's lower lanes.
inline Box laneBox(__m128d lo, __m128d loZ, __m128d hi, __m128d hiZ) {
  Box box;
  _mm_storeu_pd(&box.lo.x, lo);
  _mm_store_sd(&box.lo.z, loZ);
  _mm_storeu_pd(&box.hi.x, hi);
  _mm_store_sd(&box.hi.z, hiZ);
  return box;
}

// A union of boxes held in lanes while it grows, as Box::extend(const Box&) grows it (minpd(b, lo)
// is its std::min(lo, b)): a Box the loop passes on by reference would be stored at every step.
class BoxUnion {
 public:
  void extend(const Box& b) {
    m_lo = _mm_min_pd(_mm_loadu_pd(&b.lo.x), m_lo);
    m_loZ = _mm_min_sd(_mm_load_sd(&b.lo.z), m_loZ);
    m_hi = _mm_max_pd(_mm_loadu_pd(&b.hi.x), m_hi);
    m_hiZ = _mm_max_sd(_mm_load_sd(&b.hi.z), m_hiZ);
  }
  Box box() const { return laneBox(m_lo, m_loZ, m_hi, m_hiZ); }

 private:
  __m128d m_lo = _mm_set1_pd(kInfinity), m_loZ = m_lo, m_hi = _mm_set1_pd(-kInfinity), m_hiZ = m_hi;
};

// Triangle::bounds(), bit for bit, in SSE2 lanes: the empty box takes the three vertices in turn
// (Triangle::vertex()'s sums), each step Box::extend()'s std::min(lo, v), which is minsd(v, lo)
// (a NaN coordinate leaves the bound as it was), and likewise the maximum. GCC compiled the empty
// box's first steps as a compare and three masks a coordinate, and the build takes a box per
// reference at the nested level.
inline Box triangleBox(const Triangle& t) {
  const __m128d p0 = _mm_loadu_pd(&t.p0.x), p0z = _mm_load_sd(&t.p0.z);
  const __m128d p1 = _mm_add_pd(p0, _mm_loadu_pd(&t.e1.x)), p1z = _mm_add_sd(p0z, _mm_load_sd(&t.e1.z));
  const __m128d p2 = _mm_add_pd(p0, _mm_loadu_pd(&t.e2.x)), p2z = _mm_add_sd(p0z, _mm_load_sd(&t.e2.z));
  __m128d lo = _mm_set1_pd(kInfinity), hi = _mm_set1_pd(-kInfinity), loZ = lo, hiZ = hi;
  auto take = [&](__m128d v, __m128d vz) {
    lo = _mm_min_pd(v, lo);
    hi = _mm_max_pd(v, hi);
    loZ = _mm_min_sd(vz, loZ);
    hiZ = _mm_max_sd(vz, hiZ);
  };
  take(p0, p0z);
  take(p1, p1z);
  take(p2, p2z);
  return laneBox(lo, loZ, hi, hiZ);
}

// Sphere::bounds(), bit for bit, the same way for a round sphere (the box of center ∓ radius, taken
// in that order); an ellipsoid's or a cone's is its own.
inline Box sphereBox(const Sphere& s) {
  if (s.ellipsoid || s.cone) return s.bounds();
  const __m128d c = _mm_loadu_pd(&s.center.x), cz = _mm_load_sd(&s.center.z), r = _mm_set1_pd(s.radius);
  const __m128d lo = _mm_min_pd(_mm_add_pd(c, r), _mm_min_pd(_mm_sub_pd(c, r), _mm_set1_pd(kInfinity)));
  const __m128d hi = _mm_max_pd(_mm_add_pd(c, r), _mm_max_pd(_mm_sub_pd(c, r), _mm_set1_pd(-kInfinity)));
  const __m128d loZ = _mm_min_sd(_mm_add_sd(cz, r), _mm_min_sd(_mm_sub_sd(cz, r), _mm_set1_pd(kInfinity)));
  const __m128d hiZ = _mm_max_sd(_mm_add_sd(cz, r), _mm_max_sd(_mm_sub_sd(cz, r), _mm_set1_pd(-kInfinity)));
  return laneBox(lo, loZ, hi, hiZ);
}

// Maps primitives to the cells they overlap. Cells are tested grown by a margin so that
// rounding in the overlap tests, in the hit routines and in the DDA's cell boundaries can never
// leave a primitive out of a cell the ray's computed hit lies in: the margin is a millionth of
// a cell plus 1e-11 of the coordinates' magnitude, thousands of times the rounding error of
// either, and costs only the rare extra reference for a primitive within it of a cell boundary.
class Binner {
 public:
  Binner(const Box& bounds, GridResolution res) : m_lo(bounds.lo), m_n{res.nx, res.ny, res.nz} {
    const Vec3 size = bounds.size();
    for (int a = 0; a < 3; ++a) {
      m_cell[a] = size[a] / m_n[a];
      m_inv[a] = m_n[a] / size[a];
    }
    m_magnitude = std::max(maxAbs(bounds.lo), maxAbs(bounds.hi));
  }
  // A nested grid: cells computed as the walk computes them (walk.h), the margin's
  // magnitude that of the whole grid.
  Binner(const Vec3& lo, const Vec3& topCell, const Vec3& topInv, const std::uint8_t n[3], double magnitude)
      : m_lo(lo), m_n{n[0], n[1], n[2]}, m_magnitude(magnitude) {
    for (int a = 0; a < 3; ++a) {
      m_cell[a] = topCell[a] / m_n[a];
      m_inv[a] = m_n[a] * topInv[a];
    }
  }
  double magnitude() const { return m_magnitude; }
  // How many cells the box touches, grown by the margin as the binning grows it.
  std::size_t boxCells(const Box& box) const {
    if (!isFinite(box.lo) || !isFinite(box.hi)) return 0;
    return boxCells(box, std::max(maxAbs(box.lo), maxAbs(box.hi)));
  }
  // The same for a finite box whose largest coordinate magnitude is already known.
  std::size_t boxCells(const Box& box, double boxMagnitude) const {
    int lo[3], hi[3];
    return range(box, marginFor(boxMagnitude), lo, hi);
  }

  // Calls emit(linear cell index) once for every cell the triangle overlaps.
  template <class Emit>
  void triangle(const Triangle& t, Emit&& emit) const {
    triangle(t, triangleBox(t), emit, [](std::size_t) { return true; });
  }
  // The same for a triangle whose bounding box (t.bounds()) the caller already has, and only
  // if admit(boxCells(box)) says so (a finite box); returns boxCells(box). The nested level's
  // growth cap sums those counts as it bins, so that it need not take the boxes again.
  template <class Emit, class Admit>
  std::size_t triangle(const Triangle& t, const Box& box, Emit&& emit, Admit&& admit) const {
    if (!isFinite(box.lo) || !isFinite(box.hi)) return 0;  // NaN or infinite: never hit
    const Vec3 a = t.vertex(0), b = t.vertex(1), c = t.vertex(2);
    const Vec3 margin = marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi)));
    int lo[3], hi[3];
    const std::size_t cells = range(box, margin, lo, hi);
    if (!admit(cells)) return cells;
    if (cells == 1) {
      emit(linear(lo[0], lo[1], lo[2]));
      return cells;
    }
    const Vec3 half = m_cell * 0.5 + margin;
    if (cells <= kExactTestsUpTo) {
      exactTests(a, b, c, half, lo, hi, emit);
      return cells;
    }
    // Every coordinate below, relative to the first cell's centre, is within the triangle's
    // extent plus two cells.
    const Vec3 origin = centre(lo[0], lo[1], lo[2]);
    const double scale = maxComponent(box.size() + m_cell * 2);
    const TriangleBoxSieve sieve(a, b, c, origin, half, scale);
    // Rows along the sieve's row axis: only the boxes its rowSpan() leaves are classified. The
    // pad dwarfs the rounding of the centres (ulps of the grid's magnitude) and of the
    // projections (ulps of scale), and is still a billionth of them.
    const double pad = 1e-9 * (m_magnitude + scale);
    if (sieve.rowAxis() == 0)
      sieveRows<0>(sieve, a, b, c, origin, half, pad, lo, hi, emit);
    else if (sieve.rowAxis() == 1)
      sieveRows<1>(sieve, a, b, c, origin, half, pad, lo, hi, emit);
    else
      sieveRows<2>(sieve, a, b, c, origin, half, pad, lo, hi, emit);
    return cells;
  }

  // What triangle() computes, the slow way: the exact test on every cell of the bounding box.
  template <class Emit>
  void triangleByExactTests(const Triangle& t, Emit&& emit) const {
    const Box box = triangleBox(t);
    if (!isFinite(box.lo) || !isFinite(box.hi)) return;
    const Vec3 margin = marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi)));
    int lo[3], hi[3];
    if (range(box, margin, lo, hi) == 1) {
      emit(linear(lo[0], lo[1], lo[2]));
      return;
    }
    exactTests(t.vertex(0), t.vertex(1), t.vertex(2), m_cell * 0.5 + margin, lo, hi, emit);
  }

  template <class Emit>
  void sphere(const Sphere& s, Emit&& emit) const {
    sphere(s, sphereBox(s), emit, [](std::size_t) { return true; });
  }
  // The same for a sphere whose bounding box (s.bounds()) the caller already has, with admit as
  // in triangle(); returns boxCells(box).
  template <class Emit, class Admit>
  std::size_t sphere(const Sphere& s, const Box& box, Emit&& emit, Admit&& admit) const {
    if (!isFinite(box.lo) || !isFinite(box.hi)) return 0;
    const Vec3 margin = marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi)));
    int lo[3], hi[3];
    const std::size_t cells = range(box, margin, lo, hi);
    if (!admit(cells) || !std::isfinite(s.radius)) return cells;  // no radius: a box but in no cell
    if (cells == 1) {
      emit(linear(lo[0], lo[1], lo[2]));
      return cells;
    }
    const double radius = s.cone ? 0.0 : boundingRadius(s);
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const Vec3 c = centre(x, y, z);
          const Box cellBox{c - m_cell * 0.5 - margin, c + m_cell * 0.5 + margin};
          if (s.cone ? coneMayOverlapBox(s.coneSide(), cellBox) : sphereOverlapsBox(s.center, radius, cellBox))
            emit(linear(x, y, z));
        }
    return cells;
  }

 private:
  // Up to this many cells the exact test costs less than setting up the sieve (docs/grid.md,
  // "Build: levers tried").
  static constexpr std::size_t kExactTestsUpTo = 2;
  static constexpr int kShortRow = 3;

  template <class Emit>
  void exactTests(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& half, const int lo[3], const int hi[3],
                  Emit&& emit) const {
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x)
          if (triangleOverlapsBoxSat(a, b, c, centre(x, y, z), half)) emit(linear(x, y, z));
  }

  // The cells lo..hi classified row by row along axis A, the sieve's row axis.
  template <int A, class Emit>
  void sieveRows(const TriangleBoxSieve& sieve, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& origin,
                 const Vec3& half, double pad, const int lo[3], const int hi[3], Emit&& emit) const {
    constexpr int B = A == 0 ? 1 : 0, C = A == 2 ? 1 : 2;
    const double rowLo = componentOf<A>(m_lo), rowCell = componentOf<A>(m_cell), rowInv = componentOf<A>(m_inv);
    const double rowOrigin = componentOf<A>(origin);
    const std::size_t stride = A == 0 ? 1 : (A == 1 ? std::size_t(m_n[0]) : std::size_t(m_n[0]) * m_n[1]);
    // Rows of at most kShortRow cells are classified whole, without the plane's span: its two
    // divisions and the cells' bounds cost more than the cell or so they would save (small
    // triangles in the nested level, the usual case). classifyInRow() tests the plane itself, so
    // the verdicts are the same.
    const bool shortRow = hi[A] - lo[A] < kShortRow;
    int cell[3];
    for (cell[C] = lo[C]; cell[C] <= hi[C]; ++cell[C])
      for (cell[B] = lo[B]; cell[B] <= hi[B]; ++cell[B]) {
        cell[A] = lo[A];
        // Only the A component changes along the row; each is computed as centre() - origin
        // computes it, so classification sees the same values.
        Vec3 rel = centre(cell[0], cell[1], cell[2]) - origin;
        bool rowSure;
        int from = lo[A], to = hi[A];
        if (shortRow) {
          if (!sieve.rowMeets<A>(rel, rowSure)) continue;
        } else {
          double spanLo, spanHi;
          if (!sieve.rowSpan<A>(rel, pad, spanLo, spanHi, rowSure)) continue;
          // Cells whose centre lies in [spanLo, spanHi] (relative to origin) along the row: from
          // the ceiling of the first's position in cells to the floor of the last's, clamped to
          // the row (where both are at least 0, so that truncation gives them).
          const double first = (spanLo + rowOrigin - rowLo) * rowInv - 0.5;
          const double last = (spanHi + rowOrigin - rowLo) * rowInv - 0.5;
          if (first > lo[A]) from = first > hi[A] ? hi[A] + 1 : int(first) + (double(int(first)) < first);
          if (last < hi[A]) to = last < lo[A] ? lo[A] - 1 : int(last);
        }
        cell[A] = from;
        std::size_t index = linear(cell[0], cell[1], cell[2]);
        for (int i = from; i <= to; ++i, index += stride) {
          const double along = rowLo + (i + 0.5) * rowCell;
          if constexpr (A == 0) rel.x = along - rowOrigin;
          if constexpr (A == 1) rel.y = along - rowOrigin;
          if constexpr (A == 2) rel.z = along - rowOrigin;
          const auto verdict = sieve.classifyInRow<A>(rel, rowSure);
          if (verdict == TriangleBoxSieve::kOverlaps) {
            emit(index);
          } else if (verdict == TriangleBoxSieve::kUnsure) {
            cell[A] = i;
            if (triangleOverlapsBoxSat(a, b, c, centre(cell[0], cell[1], cell[2]), half)) emit(index);
          }
        }
      }
  }

  Vec3 marginFor(double primMagnitude) const {
    const double absolute = 1e-11 * std::max(m_magnitude, primMagnitude);
    return m_cell * 1e-6 + Vec3(absolute);
  }

  // Cells overlapping the grown box, clamped to the grid; returns how many.
  std::size_t range(const Box& box, const Vec3& margin, int lo[3], int hi[3]) const {
    std::size_t count = 1;
    for (int a = 0; a < 3; ++a) {
      lo[a] = index(box.lo[a] - margin[a], a);
      hi[a] = index(box.hi[a] + margin[a], a);
      count *= std::size_t(hi[a] - lo[a] + 1);
    }
    return count;
  }
  // floor((coord - lo) / cell) clamped to the grid: clamped first, where truncation is the
  // floor. Cheaper than std::floor (no SSE4.1: a dozen instructions) and branch-free.
  int index(double coord, int a) const {
    const double f = (coord - m_lo[a]) * m_inv[a];
    return int(std::min(double(m_n[a] - 1), std::max(0.0, f)));
  }
  Vec3 centre(int x, int y, int z) const {
    return {m_lo.x + (x + 0.5) * m_cell.x, m_lo.y + (y + 0.5) * m_cell.y, m_lo.z + (z + 0.5) * m_cell.z};
  }
  std::size_t linear(int x, int y, int z) const {
    return (std::size_t(z) * m_n[1] + std::size_t(y)) * m_n[0] + std::size_t(x);
  }

  Vec3 m_lo, m_cell, m_inv;
  int m_n[3];
  double m_magnitude = 0;
};

}  // namespace raygrid
