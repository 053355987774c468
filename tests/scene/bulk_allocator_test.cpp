// The big arrays' allocator: both sizes of block (operator new below 2 MiB, huge pages from it),
// and the two ways of constructing elements (left for the caller's loops, or as std::vector does).
#include "raygrid/scene/bulk_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {
namespace {

// A plain struct with default member initialisers, as the scene's are.
struct Item {
  double x = 1.5;
  int material = -1;
};

// Elements a SceneVector makes are value-initialised like a std::vector's, at both block sizes.
TEST(BulkAllocator, SceneVectorConstructsElementsAsStdVectorDoes) {
  for (const std::size_t n : {std::size_t(10), std::size_t(4) << 20 >> 4}) {  // 160 bytes, 4 MiB
    SceneVector<Item> v;
    v.resize(n);
    ASSERT_EQ(v.size(), n);
    for (std::size_t i = 0; i < n; i += n / 7 + 1) {
      EXPECT_EQ(v[i].x, 1.5) << n << " items, item " << i;
      EXPECT_EQ(v[i].material, -1) << n << " items, item " << i;
    }
    EXPECT_EQ(v.back().material, -1);
    v.emplace_back();
    EXPECT_EQ(v.back().x, 1.5);
  }
}

// A big block is 2 MiB aligned (what madvise needs for huge pages); a small one as T asks.
TEST(BulkAllocator, BigBlocksAreHugePageAligned) {
  SceneVector<TriangleDesc> big;
  big.reserve((std::size_t(3) << 20) / sizeof(TriangleDesc));
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(big.data()) % (std::size_t(2) << 20), 0u);
  BulkVector<std::uint32_t> small(16);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(small.data()) % alignof(std::uint32_t), 0u);
}

// The scene's readers append and move whole lists: copies between SceneVectors keep every element.
TEST(BulkAllocator, SceneListsCopyAndMove) {
  SceneDesc a;
  for (int i = 0; i < 1000; ++i) {
    TriangleDesc t;
    t.material = i;
    a.triangles.push_back(t);
  }
  SceneDesc b = a;
  ASSERT_EQ(b.triangles.size(), 1000u);
  EXPECT_EQ(b.triangles[999].material, 999);
  SceneDesc c = std::move(b);
  EXPECT_EQ(c.triangles[500].material, 500);
}

}  // namespace
}  // namespace raygrid
