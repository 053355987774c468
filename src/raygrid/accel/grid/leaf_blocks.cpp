// Blocks of four triangles for the crowded leaves: a count per leaf, a threshold, the leaves laid
// out again with their two words, then the blocks filled in parallel.
#include "raygrid/accel/grid/leaf_blocks.h"

#include <algorithm>
#include <cstdlib>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "raygrid/accel/grid/grid.h"

namespace raygrid {

namespace {

constexpr std::size_t kLeafGrain = 4096;

// How many of the references [begin, end) are triangles: they come first (leaf_pairs.h).
std::uint32_t leadingTriangles(const BulkVector<std::uint32_t>& refs, std::uint32_t begin, std::uint32_t end) {
  std::uint32_t i = begin;
  while (i < end && !(refs[i] & gridref::kSphereBit)) ++i;
  return i - begin;
}

}  // namespace

std::size_t blockBudget(std::size_t byteLimit) {
  if (const char* e = std::getenv("RAYGRID_BLOCK_MIB")) return std::size_t(std::atof(e) * 1048576);
  return std::min(byteLimit, kMaxBlockBudget);
}

LeafBlocks planLeafBlocks(std::span<const std::uint32_t> tris, std::size_t refs, std::size_t byteLimit) {
  LeafTriangleCounts counts;
  for (const std::uint32_t n : tris) counts.add(n);
  return planLeafBlocks(counts, refs, byteLimit);
}

LeafBlocks planLeafBlocks(const LeafTriangleCounts& counts, std::size_t refs, std::size_t byteLimit) {
  LeafBlocks out;
  // The threshold: the smallest count whose leaves and all larger ones fit, bytes per bucket.
  const std::size_t budget = blockBudget(byteLimit);
  std::uint32_t threshold = 0xffffffffu;  // none, until a bucket fits
  std::size_t total = 0;
  for (std::uint32_t n = LeafTriangleCounts::kBuckets; n >= 4; --n) {
    const std::size_t bytes = counts.quads[n] * sizeof(TriangleQuad) + counts.leaves[n] * 2 * sizeof(std::uint32_t);
    total += bytes;
    if (total > budget) break;
    if (bytes > 0) threshold = n;  // the smallest leaf served, as reported
  }
  std::size_t quads = 0, blocked = 0;
  for (std::uint32_t n = std::max(threshold, 4u); n <= LeafTriangleCounts::kBuckets; ++n) {
    quads += counts.quads[n];
    blocked += counts.leaves[n];
  }
  // The offsets' top bit marks the blocked leaves, so the references must stay below it.
  if (quads == 0 || refs + 2 * blocked > gridleaf::kOffsetMask) return out;
  out.quads.resize(quads);
  out.blockedLeaves = blocked;
  out.minTriangles = threshold;
  return out;
}

std::vector<BlockedLeaf> blockedLeaves(std::span<const std::uint32_t> tris, const LeafBlocks& blocks) {
  std::vector<BlockedLeaf> out;
  out.reserve(blocks.blockedLeaves);
  for (std::size_t l = 0; l < tris.size(); ++l)
    if (tris[l] >= blocks.minTriangles) out.push_back({std::uint32_t(l), tris[l] / 4});
  return out;
}

void shiftLeafOffsets(std::span<const BlockedLeaf> blocked, std::span<std::uint32_t> offsets) {
  std::uint32_t shift = 0;
  std::size_t from = 0;
  for (const BlockedLeaf& b : blocked) {
    for (; from < b.leaf; ++from) offsets[from] += shift;
    offsets[from++] = (offsets[b.leaf] + shift) | gridleaf::kBlocked;
    shift += 2;
  }
  for (; from < offsets.size(); ++from) offsets[from] += shift;
}

void writeLeafBlockWords(std::span<const BlockedLeaf> blocked, std::span<const std::uint32_t> offsets,
                         std::span<std::uint32_t> refs) {
  std::uint32_t block = 0;
  for (const BlockedLeaf& b : blocked) {
    const std::uint32_t at = offsets[b.leaf] & gridleaf::kOffsetMask;
    refs[at] = block;
    refs[at + 1] = b.blocks;
    block += b.blocks;
  }
}

void layOutLeafBlocks(std::span<const std::uint32_t> tris, const LeafBlocks& blocks, std::span<std::uint32_t> offsets,
                      std::span<std::uint32_t> refs) {
  const std::vector<BlockedLeaf> blocked = blockedLeaves(tris, blocks);
  shiftLeafOffsets(blocked, offsets);
  writeLeafBlockWords(blocked, offsets, refs);
}

void fillLeafBlocks(std::span<const Triangle> triangles, std::span<const std::uint32_t> offsets,
                    std::span<const std::uint32_t> refs, LeafBlocks& blocks) {
  const std::size_t leaves = offsets.size() - 1;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves, kLeafGrain),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t l = range.begin(); l != range.end(); ++l) {
                        if (!(offsets[l] & gridleaf::kBlocked)) continue;
                        const std::uint32_t at = offsets[l] & gridleaf::kOffsetMask;
                        const std::uint32_t first = refs[at], n = refs[at + 1];
                        for (std::uint32_t b = 0; b < n; ++b) {
                          TriangleQuad& q = blocks.quads[first + b];
                          for (int k = 0; k < 4; ++k) {
                            const Triangle& t = triangles[refs[at + 2 + 4 * b + k] & gridref::kIndexMask];
                            for (int a = 0; a < 3; ++a) {
                              q.e1[a][k] = t.e1[a];
                              q.e2[a][k] = t.e2[a];
                              q.p0[a][k] = t.p0[a];
                            }
                          }
                        }
                      }
                    });
}

LeafBlocks addLeafBlocks(std::span<const Triangle> triangles, BulkVector<std::uint32_t>& leafOffsets,
                         BulkVector<std::uint32_t>& leafRefs, std::size_t byteLimit) {
  if (leafOffsets.size() < 2) return {};
  const std::size_t leaves = leafOffsets.size() - 1;
  // Per leaf its triangles. Every array here is a BulkVector written whole by the loops: over
  // millions of leaves, zero-filled small pages cost more than all the rest.
  BulkVector<std::uint32_t> tris(leaves);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves, kLeafGrain),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t l = range.begin(); l != range.end(); ++l)
                        tris[l] = leadingTriangles(leafRefs, leafOffsets[l], leafOffsets[l + 1]);
                    });
  LeafBlocks out = planLeafBlocks(tris, leafRefs.size(), byteLimit);
  if (out.quads.empty()) return out;
  // The new offsets and each blocked leaf's two words, in one pass; then the references moved
  // and the blocks filled, in parallel.
  BulkVector<std::uint32_t> offsets(leafOffsets.begin(), leafOffsets.end());
  BulkVector<std::uint32_t> refs(leafRefs.size() + 2 * out.blockedLeaves);
  layOutLeafBlocks(tris, out, offsets, refs);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, leaves, kLeafGrain), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t l = range.begin(); l != range.end(); ++l) {
          const std::uint32_t to = (offsets[l] & gridleaf::kOffsetMask) + (offsets[l] & gridleaf::kBlocked ? 2 : 0);
          std::copy(leafRefs.begin() + leafOffsets[l], leafRefs.begin() + leafOffsets[l + 1], refs.begin() + to);
        }
      });
  fillLeafBlocks(triangles, offsets, refs, out);
  leafOffsets = std::move(offsets);
  leafRefs = std::move(refs);
  return out;
}

}  // namespace raygrid
