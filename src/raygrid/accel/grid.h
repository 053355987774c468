// Uniform grid over triangles and spheres: flat cell offsets into one reference array, 3D-DDA.
// Built once in two linear passes (count, fill); traversal is const, allocation-free, thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "raygrid/accel/traversal_stats.h"
#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/triangle.h"
#include "raygrid/math/box.h"

namespace raygrid {

// Cells along x, y, z; all zero means "choose automatically".
struct GridResolution {
  int nx = 0, ny = 0, nz = 0;
  bool isAuto() const { return nx == 0 && ny == 0 && nz == 0; }
  // "auto", "N" (N×N×N) or "NXxNYxNZ". Throws std::invalid_argument with a clear message.
  static GridResolution parse(std::string_view text);
  std::string str() const;
  constexpr bool operator==(const GridResolution&) const = default;
};

struct GridSettings {
  GridResolution resolution;                            // auto by default
  std::size_t memoryLimitBytes = std::size_t(4) << 30;  // refuse grids larger than this
};

// Occupancy of a built grid, for `raygrid info` and for tuning.
struct GridStats {
  std::size_t cells = 0;
  std::size_t nonEmptyCells = 0;
  std::size_t totalRefs = 0;          // sum over cells of the references they hold
  std::size_t maxRefsPerCell = 0;
  double meanRefsPerCell = 0;         // over all cells
  double meanRefsPerNonEmptyCell = 0;
  std::size_t multiCellPrims = 0;     // primitives referenced from more than one cell
  std::size_t outliers = 0;           // huge primitives kept out of the cells, tested on every ray
};

// Cell references are 32 bits: the kind, whether the primitive lies in more than one cell (only
// those need the mailbox), and the index. Unflagged references order as the brute force does:
// triangles before spheres, each by index, which is how equal-t ties are broken.
namespace gridref {
constexpr std::uint32_t kSphereBit = 0x80000000u;
constexpr std::uint32_t kMultiCellBit = 0x40000000u;
constexpr std::uint32_t kIndexMask = 0x3fffffffu;
constexpr std::uint32_t kMaxIndex = kIndexMask - 1;  // keeps 0xffffffff free as the empty slot
constexpr std::uint32_t key(std::uint32_t ref) { return ref & ~kMultiCellBit; }
}  // namespace gridref

// The automatic rule: about lambda·N cells, cubic cells spread over the box's aspect, where an
// axis thinner than a cell gets one cell and the others share the count. Each axis in
// [1, maxPerAxis]. See docs/grid.md for the measurement behind kAutoLambda.
constexpr double kAutoLambda = 2.0;
constexpr int kAutoMaxPerAxis = 1024;
GridResolution autoResolution(const Box& bounds, std::size_t primitiveCount, double lambda = kAutoLambda,
                              int maxPerAxis = kAutoMaxPerAxis);

// Grid bounds for a box of primitives (outliers excluded): the box grown on every side by a cushion relative to its
// largest extent, so that a flat box (one planar quad) still has thickness on every axis.
Box cushionedBounds(const Box& primitives);

class Grid {
 public:
  // Keeps views of the arrays: they must outlive the grid and stay in place (World owns them).
  // Throws std::runtime_error when the grid would exceed settings.memoryLimitBytes, or when
  // there are more primitives than references can address.
  void build(std::span<const Triangle> triangles, std::span<const Sphere> spheres, const GridSettings& settings);

  // Nearest hit among triangles and spheres with t in (0, tmax): the same Hit (t, primitive,
  // u, v) as testing every primitive in order (triangles, then spheres) would give.
  [[nodiscard]] std::optional<Hit> intersect(const Ray& r, double tmax, TraversalStats* stats) const;
  // Whether any triangle or sphere is hit with t in (0, tmax); stops at the first.
  [[nodiscard]] bool occluded(const Ray& r, double tmax, TraversalStats* stats) const;

  GridResolution resolution() const { return m_res; }
  Box bounds() const { return m_bounds; }
  std::size_t cellCount() const { return std::size_t(m_res.nx) * m_res.ny * m_res.nz; }
  std::size_t memoryBytes() const;
  double buildSeconds() const { return m_buildSeconds; }
  GridStats occupancy() const;

  // Raw cell contents, for tests and statistics: references of cell (x, y, z).
  std::span<const std::uint32_t> cell(int x, int y, int z) const;
  // Primitives far larger than the rest (a floor under a small object), kept out of the cells
  // so that the grid covers the object; they are tested on every ray.
  std::span<const std::uint32_t> outliers() const { return m_outliers; }

 private:
  template <class Visitor>
  void walk(const Ray& r, double tmax, Visitor& visit) const;

  std::span<const Triangle> m_triangles;
  std::span<const Sphere> m_spheres;
  GridResolution m_res{1, 1, 1};
  Box m_bounds;
  Vec3 m_cellSize{1, 1, 1};
  Vec3 m_invCellSize{1, 1, 1};
  std::vector<std::uint32_t> m_offsets;  // cellCount() + 1 entries; cell c is [m_offsets[c], m_offsets[c+1])
  std::vector<std::uint32_t> m_refs;
  // One bit per cell, set when the cell holds references: the walk checks it before touching
  // m_offsets, so crossing empty space reads a cache-resident array 32 times smaller.
  std::vector<std::uint64_t> m_occupied;
  std::vector<std::uint32_t> m_outliers;  // references (no multi-cell bit), ascending
  std::size_t m_multiCellPrims = 0;
  double m_buildSeconds = 0;
};

// Bytes of a grid with `cells` cells and `refs` references: offsets, references and the
// occupancy bits (outliers, a few words, aside).
constexpr std::size_t gridMemoryBytes(std::size_t cells, std::size_t refs) {
  return (cells + 1) * sizeof(std::uint32_t) + refs * sizeof(std::uint32_t) + (cells + 63) / 64 * sizeof(std::uint64_t);
}

}  // namespace raygrid
