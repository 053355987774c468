// The kept blocks behind BulkAllocator: a freed large block comes back for the next block of its
// size and alignment, never for another, and no more are kept than the bounds allow.
#include "raygrid/scene/block_cache.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "raygrid/geometry/triangle_quad.h"
#include "raygrid/scene/bulk_allocator.h"

namespace raygrid {
namespace {

TEST(BlockCache, AFreedBlockComesBackForTheSameSizeAndAlignmentOnly) {
  blockcache::release();
  const std::size_t bytes = std::size_t(1) << 20;
  void* p = std::aligned_alloc(64, bytes);
  ASSERT_NE(p, nullptr);
  blockcache::give(p, bytes, 64);
  EXPECT_EQ(blockcache::take(bytes + 64, 64), nullptr);
  EXPECT_EQ(blockcache::take(bytes, 32), nullptr);
  EXPECT_EQ(blockcache::take(bytes, 64), p);
  EXPECT_EQ(blockcache::take(bytes, 64), nullptr);  // taken once
  std::free(p);
}

TEST(BlockCache, KeepsAtMostItsBoundsTheOldestGoingFirst) {
  blockcache::release();
  const std::size_t bytes = blockcache::kMaxBytes / 4;
  std::vector<void*> given;
  for (int k = 0; k < 6; ++k) {
    given.push_back(std::aligned_alloc(64, bytes));
    blockcache::give(given.back(), bytes, 64);
  }
  // Four fit in kMaxBytes: the last four given, newest first.
  for (int k = 5; k >= 2; --k) EXPECT_EQ(blockcache::take(bytes, 64), given[std::size_t(k)]) << k;
  EXPECT_EQ(blockcache::take(bytes, 64), nullptr);
  for (int k = 2; k < 6; ++k) std::free(given[std::size_t(k)]);
  // Small blocks: never more than kMaxBlocks.
  given.clear();
  const std::size_t small = blockcache::kMinBytes;
  for (std::size_t k = 0; k < blockcache::kMaxBlocks + 3; ++k) {
    given.push_back(std::aligned_alloc(64, small));
    blockcache::give(given.back(), small, 64);
  }
  std::size_t back = 0;
  while (void* p = blockcache::take(small, 64)) {
    std::free(p);
    ++back;
  }
  EXPECT_EQ(back, blockcache::kMaxBlocks);
}

// Through BulkVector: a vector's freed block serves the next vector of its size, and a block of
// the same size but another alignment (the leaf blocks want 32 bytes) is not mistaken for it.
TEST(BlockCache, BulkVectorsReuseFreedBlocksOfTheirSizeAndAlignment) {
  blockcache::release();
  const std::size_t n = (std::size_t(3) << 20) / sizeof(std::uint32_t);
  const std::uint32_t* first = nullptr;
  {
    BulkVector<std::uint32_t> v(n);
    first = v.data();
  }
  BulkVector<std::uint32_t> again(n);
  EXPECT_EQ(again.data(), first);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(again.data()) % (std::size_t(2) << 20), 0u);
  const std::size_t quadCount = (std::size_t(1) << 20) / sizeof(TriangleQuad);
  const std::uint8_t* freed = nullptr;
  {
    BulkVector<std::uint8_t, false> bytes(quadCount * sizeof(TriangleQuad));  // aligned to 16
    freed = bytes.data();
  }
  BulkVector<TriangleQuad, false> quads(quadCount);
  EXPECT_NE(static_cast<const void*>(quads.data()), static_cast<const void*>(freed));
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(quads.data()) % alignof(TriangleQuad), 0u);
}

}  // namespace
}  // namespace raygrid
