// The grid's nested level: crowded top cells split into uniform grids of their own, and the
// leaf cells traversal reads. Private to the accel layer: built by Grid::build (build.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/grid/leaf_blocks.h"

namespace raygrid {

// What the top level's binning hands the nested level: the primitives, the top grid's geometry
// and its references, cell c holding refs[offsets[c], offsets[c + 1]) in key order.
struct TopBinning {
  std::span<const Triangle> triangles;
  std::span<const Sphere> spheres;
  GridResolution res;
  Vec3 lo, cellSize, invCellSize;
  double magnitude = 0;  // of the grid's coordinates, for the overlap margin
  std::span<const std::uint32_t> offsets, refs;
};

// The leaves: per top cell its record (first leaf, nested resolution, box), and the leaf offsets
// and references, each leaf padded to pairs (leaf_pairs.h).
struct LeafLevel {
  BulkVector<GridTopCell> top;
  BulkVector<std::uint32_t> leafOffsets, leafRefs;
  LeafBlocks blocks;
  std::size_t nestedGrids = 0;
};

// With `nest`, a top cell holding more than settings.nestThreshold references gets a grid of about
// settings.nestedLambda cells per reference (coarsened for long primitives, see build_nested.cpp);
// without, every occupied top cell is one leaf (a flat grid). Each occupied cell's box
// (build_cell_bounds.h) is set on the way. With `blocks`, the crowded leaves get blocks of four
// triangles, as addLeafBlocks() (leaf_blocks.h) gives them, within what the memory limit
// leaves. std::nullopt when the leaves would pass settings.memoryLimitBytes. Throws
// std::runtime_error past 2^32 leaves or references.
std::optional<LeafLevel> buildLeafLevel(const TopBinning& in, const GridSettings& settings, bool nest,
                                        bool blocks = false);

}  // namespace raygrid
