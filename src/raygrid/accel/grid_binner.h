// Maps primitives to the grid cells they overlap, exactly (separating axes, sphere distance) and
// with a safety margin. Private to the accel layer: the top level's and the nested level's builds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "raygrid/accel/grid.h"
#include "raygrid/accel/grid_overlap.h"

namespace raygrid {

inline double maxAbs(const Vec3& v) { return maxComponent(vabs(v)); }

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
  // A nested grid: cells computed as the walk computes them (grid_traverse.h), the margin's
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
    int lo[3], hi[3];
    return range(box, marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi))), lo, hi);
  }

  // Calls emit(linear cell index) once for every cell the triangle overlaps.
  template <class Emit>
  void triangle(const Triangle& t, Emit&& emit) const {
    const Vec3 a = t.vertex(0), b = t.vertex(1), c = t.vertex(2);
    Box box = t.bounds();
    if (!isFinite(box.lo) || !isFinite(box.hi)) return;  // NaN or infinite: never hit
    const Vec3 margin = marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi)));
    int lo[3], hi[3];
    const std::size_t cells = range(box, margin, lo, hi);
    if (cells == 1) {
      emit(linear(lo[0], lo[1], lo[2]));
      return;
    }
    const Vec3 half = m_cell * 0.5 + margin;
    if (cells <= kExactTestsUpTo) {
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int x = lo[0]; x <= hi[0]; ++x)
            if (triangleOverlapsBoxSat(a, b, c, centre(x, y, z), half)) emit(linear(x, y, z));
      return;
    }
    // Every coordinate below, relative to the first cell's centre, is within the triangle's
    // extent plus two cells.
    const Vec3 origin = centre(lo[0], lo[1], lo[2]);
    const TriangleBoxSieve sieve(a, b, c, origin, half, maxComponent(box.size() + m_cell * 2));
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const Vec3 cellCentre = centre(x, y, z);
          const auto verdict = sieve.classify(cellCentre - origin);
          if (verdict == TriangleBoxSieve::kOverlaps ||
              (verdict == TriangleBoxSieve::kUnsure && triangleOverlapsBoxSat(a, b, c, cellCentre, half)))
            emit(linear(x, y, z));
        }
  }

  template <class Emit>
  void sphere(const Sphere& s, Emit&& emit) const {
    const Box box = s.bounds();
    if (!isFinite(box.lo) || !isFinite(box.hi) || !std::isfinite(s.radius)) return;
    const Vec3 margin = marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi)));
    int lo[3], hi[3];
    if (range(box, margin, lo, hi) == 1) {
      emit(linear(lo[0], lo[1], lo[2]));
      return;
    }
    const double radius = boundingRadius(s);
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const Vec3 c = centre(x, y, z);
          const Box cellBox{c - m_cell * 0.5 - margin, c + m_cell * 0.5 + margin};
          if (sphereOverlapsBox(s.center, radius, cellBox)) emit(linear(x, y, z));
        }
  }

 private:
  // Up to this many cells the exact test costs less than setting up the sieve: callgrind on
  // tetra_size8 counted fewer build instructions at 2 than at 8.
  static constexpr std::size_t kExactTestsUpTo = 2;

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
  int index(double coord, int a) const {
    const double f = std::floor((coord - m_lo[a]) * m_inv[a]);
    return int(std::clamp(f, 0.0, double(m_n[a] - 1)));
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
