// Two-level uniform grid over triangles and spheres: a top grid whose crowded cells hold nested
// grids, leaf cells as offsets into one reference array, 3D-DDA at both levels. Traversal is const,
// allocation-free and thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "raygrid/accel/traversal_stats.h"
#include "raygrid/geometry/shape_lanes.h"
#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/triangle.h"
#include "raygrid/geometry/triangle_quad.h"
#include "raygrid/math/box.h"
#include "raygrid/scene/bulk_allocator.h"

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

// The nested level: a top cell holding more than kNestThreshold references gets its own grid
// of about kNestedLambda cells per reference (docs/grid.md has the measurement behind both).
constexpr double kNestedLambda = 2.0;
constexpr std::size_t kNestThreshold = 16;
constexpr int kMaxNestedPerAxis = 32;

struct GridSettings {
  GridResolution resolution;                            // of the top level; auto by default
  std::size_t memoryLimitBytes = std::size_t(4) << 30;  // refuse grids larger than this
  double lambda = 0;                                    // top-level cells per primitive for auto; 0: autoLambda(N)
  double nestedLambda = kNestedLambda;                  // 0: a flat grid, no nested level
  std::size_t nestThreshold = kNestThreshold;
};

// Occupancy of a built grid, for `raygrid info` and for tuning.
struct GridStats {
  std::size_t cells = 0;
  std::size_t nonEmptyCells = 0;
  std::size_t totalRefs = 0;  // sum over cells of the references they hold
  std::size_t maxRefsPerCell = 0;
  double meanRefsPerCell = 0;  // over all cells
  double meanRefsPerNonEmptyCell = 0;
  std::size_t multiCellPrims = 0;  // primitives referenced from more than one top cell
  std::size_t outliers = 0;        // huge primitives kept out of the cells, tested on every ray
  std::size_t nestedGrids = 0;     // top cells split into a nested grid
  std::size_t leafCells = 0;       // cells holding references directly: nested cells and unsplit top cells
  std::size_t leafRefs = 0;        // references in the leaf cells, what traversal reads
  std::size_t maxRefsPerLeaf = 0;
  std::size_t leafBlocks = 0;                  // blocks of four triangles for the quad test
  std::size_t minTrianglesPerBlockedLeaf = 0;  // the smallest leaf given blocks
  std::size_t leafBlockBytes = 0;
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

// The automatic rule (both levels): about lambda·N cells, cubic cells spread over the box's aspect, where an
// axis thinner than a cell gets one cell and the others share the count. Each axis in
// [1, maxPerAxis].
constexpr int kAutoMaxPerAxis = 1024;
GridResolution autoResolution(const Box& bounds, std::size_t primitiveCount, double lambda,
                              int maxPerAxis = kAutoMaxPerAxis);

// The top level's density when --grid is auto and no λ is given: kMaxAutoLambda cells per
// primitive while that keeps the top level within kAutoTopCells cells (its records and distance
// fields take 24 bytes a cell), then kAutoTopCells cells in all, but never fewer than
// kMinAutoLambda per primitive. Fine cells pay while the top level stays in cache; past it, each
// cell a ray crosses costs a miss. docs/grid.md has the measurement behind the three numbers.
constexpr double kMaxAutoLambda = 4.0, kMinAutoLambda = 1.0;
constexpr double kAutoTopCells = double(1 << 20);
double autoLambda(std::size_t primitiveCount);

// Grid bounds for a box of primitives (outliers excluded): the box grown on every side by a cushion relative to its
// largest extent, so that a flat box (one planar quad) still has thickness on every axis.
Box cushionedBounds(const Box& primitives);

// What a top cell holds: its first leaf cell, the nested resolution (1×1×1 when unsplit, 0×0×0
// when empty), and the box its primitives occupy within it: per axis (x, y, z lower, then x, y, z
// upper) in 255ths of the cell's frame, the cell grown by kCellBoxFrame of a cell on each side
// (build_cell_bounds.h). A ray that misses the box skips the cell's tests; one that meets it walks
// only the part of a nested grid inside it.
struct GridTopCell {
  std::uint32_t firstLeaf = 0;
  std::uint8_t n[3] = {0, 0, 0};
  std::uint8_t box[6] = {0, 0, 0, 255, 255, 255};
};

class Grid {
 public:
  // Keeps views of the arrays: they must outlive the grid and stay in place (World owns them).
  // Throws std::runtime_error when the grid would exceed settings.memoryLimitBytes (an automatic
  // resolution first halves λ until it fits, down to 10⁻³), or when there are more primitives
  // than references can address.
  void build(std::span<const Triangle> triangles, std::span<const Sphere> spheres, const GridSettings& settings);

  // Nearest hit among triangles and spheres with t in (0, tmax): the same Hit (t, primitive,
  // u, v) as testing every primitive in order (triangles, then spheres) would give.
  [[nodiscard]] std::optional<Hit> intersect(const Ray& r, double tmax, TraversalStats* stats) const;
  // Whether any triangle or sphere is hit with t in (0, tmax); stops at the first.
  [[nodiscard]] bool occluded(const Ray& r, double tmax, TraversalStats* stats) const;

  // Packets of up to kPacketSize coherent rays (a camera's neighbouring pixels, their shadow rays),
  // walked through the grid together (walk_packet.cpp): ray k, where bit k of `valid` is set, gets
  // exactly the answer of intersect(rays[k], tmax[k]) or occluded(rays[k], tmax[k]). Returns the bit
  // mask of the rays hit (occluded); intersect8 writes hits[k] for those. A packet whose rays do not
  // share their direction signs is answered ray by ray.
  static constexpr int kPacketSize = 8;
  unsigned intersect8(const Ray* rays, const double* tmax, unsigned valid, Hit* hits, TraversalStats* stats) const;
  unsigned occluded8(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats) const;
  // The same for up to kWidePacketSize rays (a 4×4 block of pixels).
  static constexpr int kWidePacketSize = 16;
  unsigned intersect16(const Ray* rays, const double* tmax, unsigned valid, Hit* hits, TraversalStats* stats) const;
  unsigned occluded16(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats) const;
  // occluded16 for rays given coordinate by coordinate (shape_lanes.h): ray k in lane k where bit
  // k of `valid` is set, other lanes holding anything finite or not; lanes 0–7 hold something
  // written whenever lanes 8–15 hold a ray. The frustum kernel reads them in place; elsewhere they
  // are unpacked and answered as occluded16 answers them.
  unsigned occludedLanes(const RayLanes& rays, unsigned valid, TraversalStats* stats) const;
  // Whether packets go through the frustum kernel on this processor (AVX-512, and not turned off
  // by RAYGRID_PACKETS=lanes or RAYGRID_SIMD=sse2): where packets beat single rays.
  static bool frustumPackets();

  GridResolution resolution() const { return m_res; }
  Box bounds() const { return m_bounds; }
  std::size_t cellCount() const { return std::size_t(m_res.nx) * m_res.ny * m_res.nz; }
  std::size_t memoryBytes() const;
  double buildSeconds() const { return m_buildSeconds; }
  GridStats occupancy() const;
  // A 64-bit hash of everything the build computes: resolution, bounds, distance fields, top
  // cells (records and boxes), leaf offsets and references, blocks, outliers and the figures of
  // occupancy(). Two builds with equal digests are, but for a collision, the same grid; for
  // checking that a change to the build leaves the grid as it was (bench/build_peer_bench
  // --digest, GridBuild tests).
  std::uint64_t digest() const;

  // Contents of top cell (x, y, z), for tests and statistics: the keys (gridref::key) of the
  // references in its leaves, ascending, each once.
  std::vector<std::uint32_t> cell(int x, int y, int z) const;
  // For top cell (x, y, z) and a ray direction in `octant` (bit a: component a negative): 0 when
  // the cell holds references, else the Chebyshev distance in cells to the nearest one that does
  // among the cells ahead of it in that octant, at most 255 (what the walk leaps by).
  int emptyDistance(int x, int y, int z, int octant) const;
  // Cells of the nested grid of top cell (x, y, z): {1, 1, 1} for an unsplit cell, {0, 0, 0} for an empty one.
  GridResolution nestedResolution(int x, int y, int z) const;
  // Primitives far larger than the rest (a floor under a small object), kept out of the cells
  // so that the grid covers the object; they are tested on every ray.
  std::span<const std::uint32_t> outliers() const { return m_outliers; }

  // What the leaf visitors of grid.cpp read: leaf l is refs[offsets[l], offsets[l + 1]) with the
  // offsets' gridleaf::kBlocked bit masked off; where that bit is set, the leaf's first two words
  // are the first block and the number of blocks holding its first triangles (leaf_blocks.h).
  struct Leaves {
    const std::uint32_t* offsets;
    const std::uint32_t* refs;
    const TriangleQuad* quads;
  };

 private:
  // One build at settings' resolution; throws (a refusal) when over the memory limit, leaving
  // the grid as it was.
  void buildOnce(std::span<const Triangle> triangles, std::span<const Sphere> spheres, const GridSettings& settings);
  // Leaf l's references (without the two words naming its blocks): [first, second) of m_leafRefs.
  std::pair<std::uint32_t, std::uint32_t> leafRefRange(std::size_t leaf) const;
  Leaves leafView() const { return {m_leafOffsets.data(), m_leafRefs.data(), m_quads.data()}; }
  template <class Visitor>
  void walk(const Ray& r, double tmax, Visitor& visit) const;
  // The frustum kernel's query (walk_frustum.h) over `width` rays, hits[k] written where found;
  // false when it cannot take the packet (then nothing is written). The rays are `packed` where
  // given (occludedLanes), else rays and tmax.
  bool frustumPacket(bool any, int width, const Ray* rays, const double* tmax, unsigned todo, Hit* hits,
                     unsigned& found, TraversalStats* stats, const RayLanes* packed = nullptr) const;
  std::size_t topIndex(int x, int y, int z) const {
    return (std::size_t(z) * m_res.ny + std::size_t(y)) * m_res.nx + std::size_t(x);
  }

  std::span<const Triangle> m_triangles;
  std::span<const Sphere> m_spheres;
  GridResolution m_res{1, 1, 1};
  Box m_bounds;
  Vec3 m_cellSize{1, 1, 1};
  Vec3 m_invCellSize{1, 1, 1};
  Vec3 m_boxFrameGrowth{0, 0, 0};  // how far a top cell's box frame reaches beyond the cell, per side
  Vec3 m_boxStep{1, 1, 1};         // a 255th of the frame's size
  // Eight fields of a byte per top cell, one per octant of directions (octant-major): 0 when the
  // cell holds references, else the Chebyshev distance to the nearest one that does ahead of it
  // (at most 255). A walk reads its ray's octant before touching m_top, and leaps through empty
  // space by it.
  // The big arrays are BulkVectors: huge pages, and written once by the build's parallel loops.
  BulkVector<std::uint8_t> m_distance;
  BulkVector<GridTopCell> m_top;            // per top cell
  BulkVector<std::uint32_t> m_leafOffsets;  // leaf l is [m_leafOffsets[l], m_leafOffsets[l + 1]) of m_leafRefs
  BulkVector<std::uint32_t> m_leafRefs;
  BulkVector<TriangleQuad> m_quads;  // blocks of four triangles of the crowded leaves
  std::size_t m_blockedLeaves = 0;   // leaves with blocks: two words each in m_leafRefs
  std::uint32_t m_minBlockedLeafTriangles = 0;

  std::size_t m_nestedGrids = 0;
  std::size_t m_topRefs = 0, m_maxTopRefs = 0;  // of the top level's binning, for occupancy()
  std::vector<std::uint32_t> m_outliers;        // references (no multi-cell bit), ascending
  std::size_t m_multiCellPrims = 0;
  double m_buildSeconds = 0;
};

// Bytes of a two-level grid: eight distance bytes and a record (16 bytes) per top cell, then the
// leaf offsets and references (outliers, a few words, and the blocks, sized afterwards, aside).
constexpr std::size_t twoLevelMemoryBytes(std::size_t topCells, std::size_t leaves, std::size_t leafRefs) {
  return topCells * (8 + sizeof(GridTopCell)) + (leaves + 1) * sizeof(std::uint32_t) + leafRefs * sizeof(std::uint32_t);
}

// A leaf offset's top bit: the leaf starts with two words naming its blocks (leaf_blocks.h).
namespace gridleaf {
constexpr std::uint32_t kBlocked = 0x80000000u;
constexpr std::uint32_t kOffsetMask = 0x7fffffffu;
}  // namespace gridleaf

}  // namespace raygrid
