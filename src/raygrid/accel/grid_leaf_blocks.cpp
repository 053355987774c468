// Blocks of four triangles for the crowded leaves: a count per leaf, a threshold, the leaves laid
// out again with their two words, then the blocks filled in parallel.
#include "raygrid/accel/grid_leaf_blocks.h"

#include <algorithm>
#include <cstdlib>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "raygrid/accel/grid.h"

namespace raygrid {

namespace {

constexpr std::size_t kLeafGrain = 4096;

// How many of the references [begin, end) are triangles: they come first (grid_leaf_pairs.h).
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

LeafBlocks addLeafBlocks(std::span<const Triangle> triangles, BulkVector<std::uint32_t>& leafOffsets,
                         BulkVector<std::uint32_t>& leafRefs, std::size_t byteLimit) {
  LeafBlocks out;
  if (leafOffsets.size() < 2) return out;
  const std::size_t leaves = leafOffsets.size() - 1;
  // Per leaf its triangles. Every array here is a BulkVector written whole by the loops: on
  // teapot_size125 (3 million leaves) zero-filled small pages cost more than all the rest.
  BulkVector<std::uint32_t> tris(leaves);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves, kLeafGrain),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t l = range.begin(); l != range.end(); ++l)
                        tris[l] = leadingTriangles(leafRefs, leafOffsets[l], leafOffsets[l + 1]);
                    });
  // Bytes per triangle count (the last bucket gathers every larger count), then the threshold.
  constexpr std::uint32_t kBuckets = 1024;
  std::vector<std::size_t> bytesOf(kBuckets + 1, 0);
  for (std::size_t l = 0; l < leaves; ++l)
    if (tris[l] >= 4)
      bytesOf[std::min(tris[l], kBuckets)] += tris[l] / 4 * sizeof(TriangleQuad) + 2 * sizeof(std::uint32_t);
  const std::size_t budget = blockBudget(byteLimit);
  std::uint32_t threshold = 0xffffffffu;  // none, until a bucket fits
  for (std::size_t n = kBuckets, total = 0; n >= 4; --n) {
    total += bytesOf[n];
    if (total > budget) break;
    if (bytesOf[n] > 0) threshold = std::uint32_t(n);  // the smallest leaf served, as reported
  }
  auto blocksOf = [&](std::size_t l) { return tris[l] >= threshold ? tris[l] / 4 : 0u; };
  std::size_t quads = 0, blocked = 0;
  for (std::size_t l = 0; l < leaves; ++l) {
    quads += blocksOf(l);
    blocked += blocksOf(l) > 0;
  }
  // The offsets' top bit marks the blocked leaves, so the references must stay below it.
  if (quads == 0 || leafRefs.size() + 2 * blocked > gridleaf::kOffsetMask) return out;

  // The new offsets and each blocked leaf's two words, in one pass; then the references moved
  // and the blocks filled, in parallel.
  BulkVector<std::uint32_t> offsets(leaves + 1);
  BulkVector<std::uint32_t> refs(leafRefs.size() + 2 * blocked);
  std::uint32_t shift = 0, block = 0;
  for (std::size_t l = 0; l < leaves; ++l) {
    offsets[l] = leafOffsets[l] + shift;
    if (const std::uint32_t n = blocksOf(l)) {
      refs[offsets[l]] = block;
      refs[offsets[l] + 1] = n;
      offsets[l] |= gridleaf::kBlocked;
      shift += 2;
      block += n;
    }
  }
  offsets[leaves] = leafOffsets[leaves] + shift;
  out.quads.resize(quads);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves, kLeafGrain),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t l = range.begin(); l != range.end(); ++l) {
                        std::uint32_t to = offsets[l] & gridleaf::kOffsetMask;
                        const bool hasBlocks = offsets[l] & gridleaf::kBlocked;
                        const std::uint32_t first = hasBlocks ? refs[to] : 0, n = hasBlocks ? refs[to + 1] : 0;
                        to += hasBlocks ? 2 : 0;
                        std::copy(leafRefs.begin() + leafOffsets[l], leafRefs.begin() + leafOffsets[l + 1],
                                  refs.begin() + to);
                        for (std::uint32_t b = 0; b < n; ++b) {
                          TriangleQuad& q = out.quads[first + b];
                          for (int k = 0; k < 4; ++k) {
                            const Triangle& t = triangles[leafRefs[leafOffsets[l] + 4 * b + k] & gridref::kIndexMask];
                            for (int a = 0; a < 3; ++a) {
                              q.e1[a][k] = t.e1[a];
                              q.e2[a][k] = t.e2[a];
                              q.p0[a][k] = t.p0[a];
                            }
                          }
                        }
                      }
                    });
  leafOffsets = std::move(offsets);
  leafRefs = std::move(refs);
  out.blockedLeaves = blocked;
  out.minTriangles = threshold;
  return out;
}

}  // namespace raygrid
