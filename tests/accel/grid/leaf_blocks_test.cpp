// The blocks of crowded leaves: which leaves get them under a budget, the layout they leave
// behind (flagged offsets, two words, references unchanged), and lanes holding the right triangles.
#include <gtest/gtest.h>

#include <vector>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/grid/leaf_blocks.h"

namespace raygrid {
namespace {

// Leaves of 2, 12, 4 and 8 triangles (then a sphere in the last), triangle i at x = i.
struct Layout {
  std::vector<Triangle> triangles;
  BulkVector<std::uint32_t> offsets{0}, refs;
  Layout() {
    std::uint32_t next = 0;
    for (const int n : {2, 12, 4, 8}) {
      for (int k = 0; k < n; ++k) {
        triangles.push_back(Triangle::fromVertices({double(next), 0, 0}, {double(next), 1, 0}, {double(next), 0, 1}));
        refs.push_back(next++);
      }
      offsets.push_back(std::uint32_t(refs.size()));
    }
    refs.push_back(gridref::kSphereBit | 0);
    offsets.back() = std::uint32_t(refs.size());
  }
};

std::size_t bytesFor(std::size_t blocks, std::size_t leaves) {
  return blocks * sizeof(TriangleQuad) + leaves * 2 * sizeof(std::uint32_t);
}

TEST(GridLeafBlocks, TheMostCrowdedLeavesComeFirstWithinTheBudget) {
  Layout a;
  // Room for the 12-triangle leaf's three blocks and its words, not for the 8-triangle one's too.
  LeafBlocks blocks = addLeafBlocks(a.triangles, a.offsets, a.refs, bytesFor(3, 1) + bytesFor(2, 1) - 1);
  EXPECT_EQ(blocks.minTriangles, 12u);
  EXPECT_EQ(blocks.blockedLeaves, 1u);
  ASSERT_EQ(blocks.quads.size(), 3u);
  // Leaf 1 is flagged, its words name blocks 0..2, and its twelve references follow them.
  EXPECT_EQ(a.offsets[0], 0u);
  EXPECT_EQ(a.offsets[1], 2u | gridleaf::kBlocked);
  EXPECT_EQ(a.offsets[2], 16u);
  EXPECT_EQ(a.offsets[4], 29u);  // 27 references and the two words
  EXPECT_EQ(a.refs[2], 0u);
  EXPECT_EQ(a.refs[3], 3u);
  for (std::uint32_t k = 0; k < 12; ++k) EXPECT_EQ(a.refs[4 + k], 2 + k);
  // Lane k of block b is the leaf's triangle 4b + k.
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(blocks.quads[b].p0[0][k], 2 + 4 * b + k);

  Layout all;
  blocks = addLeafBlocks(all.triangles, all.offsets, all.refs, bytesFor(6, 3));
  EXPECT_EQ(blocks.minTriangles, 4u);
  EXPECT_EQ(blocks.blockedLeaves, 3u);
  EXPECT_EQ(blocks.quads.size(), 6u);
  EXPECT_EQ(all.offsets[0] & gridleaf::kBlocked, 0u);  // 2 triangles: below 4, never blocked
  // The last leaf: two words, eight triangles, then the sphere, still last.
  EXPECT_EQ(all.refs[(all.offsets[3] & gridleaf::kOffsetMask) + 2 + 8], gridref::kSphereBit);
}

TEST(GridLeafBlocks, NothingChangesWhenEvenTheLargestLeafDoesNotFit) {
  Layout a;
  const Layout before;
  const LeafBlocks blocks = addLeafBlocks(a.triangles, a.offsets, a.refs, bytesFor(3, 1) - 1);
  EXPECT_TRUE(blocks.quads.empty());
  EXPECT_EQ(blocks.blockedLeaves, 0u);
  EXPECT_EQ(a.offsets, before.offsets);
  EXPECT_EQ(a.refs, before.refs);
}

TEST(GridLeafBlocks, ThePlanFromSummedCountsIsThePlanFromEveryLeaf) {
  // Counts past the last bucket (1024), below 4, odd ones; summed in two parts, as two threads
  // would, and planned within budgets from all of them to none.
  const std::vector<std::uint32_t> tris{2000, 3, 1500, 5, 4, 0, 1024, 1023, 7, 2000, 16, 4};
  LeafTriangleCounts first, second;
  for (std::size_t l = 0; l < tris.size(); ++l) (l % 2 ? first : second).add(tris[l]);
  first.merge(second);
  EXPECT_EQ(first.most, 2000u);
  for (const std::size_t budget : {std::size_t(1) << 30, std::size_t(200'000), std::size_t(50'000), std::size_t(10)}) {
    const LeafBlocks summed = planLeafBlocks(first, 10'000, budget), each = planLeafBlocks(tris, 10'000, budget);
    EXPECT_EQ(summed.quads.size(), each.quads.size()) << budget;
    EXPECT_EQ(summed.blockedLeaves, each.blockedLeaves) << budget;
    EXPECT_EQ(summed.minTriangles, each.minTriangles) << budget;
    // Every leaf of at least the threshold, and only those, is served, floor(n / 4) blocks each.
    std::size_t quads = 0, blocked = 0;
    for (const std::uint32_t n : tris)
      if (n >= each.minTriangles && !each.quads.empty()) quads += n / 4, ++blocked;
    EXPECT_EQ(each.quads.size(), quads) << budget;
    EXPECT_EQ(each.blockedLeaves, blocked) << budget;
    if (each.quads.empty()) continue;
    const std::vector<BlockedLeaf> served = blockedLeaves(tris, each);
    ASSERT_EQ(served.size(), blocked) << budget;
    for (const BlockedLeaf& b : served) EXPECT_EQ(b.blocks, tris[b.leaf] / 4) << budget;
  }
}

}  // namespace
}  // namespace raygrid
