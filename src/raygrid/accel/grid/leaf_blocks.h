// The triangles of crowded leaves copied lane by lane into blocks of four, so that a leaf's
// triangles are tested four at a time with no gather. Private to the accel layer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "raygrid/geometry/triangle.h"
#include "raygrid/geometry/triangle_quad.h"
#include "raygrid/scene/bulk_allocator.h"

namespace raygrid {

struct LeafBlocks {
  BulkVector<TriangleQuad> quads;  // every block written by fillLeafBlocks(): no zero-fill first
  std::size_t blockedLeaves = 0;   // leaves given blocks
  std::uint32_t minTriangles = 0;  // the threshold: leaves of fewer triangles have none
};

// Gives every leaf of n ≥ T triangles floor(n / 4) blocks, lane k of a block being the k-th of the
// four references it covers: such a leaf's offset gets the gridleaf::kBlocked bit, and its
// references are preceded by two words, its first block and its number of blocks; the rest of its
// triangles (two at most, leaves being padded to pairs) and its spheres are tested from the
// references. T is the smallest threshold from 4 up whose blocks and words fit in
// blockBudget(), the leaves with the most triangles (where a ray meeting the leaf tests the most)
// being served first. Leaves without blocks pay nothing: their offsets and references are as
// they were. Changes nothing when even the largest leaves' blocks do not fit.
LeafBlocks addLeafBlocks(std::span<const Triangle> triangles, BulkVector<std::uint32_t>& leafOffsets,
                         BulkVector<std::uint32_t>& leafRefs, std::size_t byteLimit);

// addLeafBlocks() in its three steps, for a builder that lays the leaves out only once (the
// nested level: a second copy of every reference was most of the blocks' build time).
// planLeafBlocks: for leaves of tris[l] leading triangles and `refs` references in all, the
// threshold, and the blocks sized but unfilled (none when none fit).
LeafBlocks planLeafBlocks(std::span<const std::uint32_t> tris, std::size_t refs, std::size_t byteLimit);

// What planLeafBlocks() reads of the leaves' triangle counts: per count from 4 up (the last
// bucket gathering every larger one) the leaves and their blocks. Summed as the leaves are laid
// out, it spares the builder a count per leaf, 4 bytes a leaf even where no leaf gets a block.
struct LeafTriangleCounts {
  static constexpr std::uint32_t kBuckets = 1024;
  std::vector<std::size_t> leaves = std::vector<std::size_t>(kBuckets + 1, 0);
  std::vector<std::size_t> quads = std::vector<std::size_t>(kBuckets + 1, 0);
  std::uint32_t most = 0;  // the largest count added
  void add(std::uint32_t triangles) {
    most = triangles > most ? triangles : most;
    if (triangles < 4) return;
    const std::uint32_t b = triangles < kBuckets ? triangles : kBuckets;
    ++leaves[b];
    quads[b] += triangles / 4;
  }
  void merge(const LeafTriangleCounts& other) {
    most = other.most > most ? other.most : most;
    for (std::uint32_t b = 0; b <= kBuckets; ++b) {
      leaves[b] += other.leaves[b];
      quads[b] += other.quads[b];
    }
  }
};
LeafBlocks planLeafBlocks(const LeafTriangleCounts& counts, std::size_t refs, std::size_t byteLimit);

// A leaf given blocks, and how many.
struct BlockedLeaf {
  std::uint32_t leaf, blocks;
};
// The leaves of tris[l] triangles that the plan gives blocks, in order.
std::vector<BlockedLeaf> blockedLeaves(std::span<const std::uint32_t> tris, const LeafBlocks& blocks);
// With blocks planned: shifts the leaf offsets (tris.size() + 1 of them, as laid out without
// blocks) to make room for the blocked leaves' two words, sets their gridleaf::kBlocked bits and
// writes the words into refs (blockedLeaves · 2 longer than the references). A blocked leaf's
// references then go right after its two words.
void layOutLeafBlocks(std::span<const std::uint32_t> tris, const LeafBlocks& blocks, std::span<std::uint32_t> offsets,
                      std::span<std::uint32_t> refs);
// layOutLeafBlocks() in two steps for the blocked leaves (in order), so that the words can be
// written after the references, once parallel copies have brought the references' fresh pages in
// (a serial first touch faults them in on one thread: docs/grid.md, "Build"): the offsets shifted
// and marked, then the words.
void shiftLeafOffsets(std::span<const BlockedLeaf> blocked, std::span<std::uint32_t> offsets);
void writeLeafBlockWords(std::span<const BlockedLeaf> blocked, std::span<const std::uint32_t> offsets,
                         std::span<std::uint32_t> refs);
// Then, once the references are in place, fills the blocks from them.
void fillLeafBlocks(std::span<const Triangle> triangles, std::span<const std::uint32_t> offsets,
                    std::span<const std::uint32_t> refs, LeafBlocks& blocks);

// What the blocks may take: at most kMaxBlockBudget (the blocks copy the triangles they cover,
// and copies beyond the caches' reach cost more than the gathers they save: docs/grid.md,
// "Build", Blocks), never more than byteLimit (the grid's own memory limit, minus what the rest of it
// takes). The environment variable RAYGRID_BLOCK_MIB replaces
// the 4 MiB, for measuring the trade.
constexpr std::size_t kMaxBlockBudget = std::size_t(4) << 20;
std::size_t blockBudget(std::size_t byteLimit);

}  // namespace raygrid
