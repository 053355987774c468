// Leaves laid out for the pair test: each leaf's run of triangles made even by repeating its last
// triangle, so that traversal tests triangles two at a time with no odd one out. Private to accel.
#pragma once

#include <algorithm>
#include <cstdint>

#include "raygrid/accel/grid/grid.h"

namespace raygrid {

// A leaf's references in key order hold its triangles first: how many there are.
inline std::uint32_t triangleRun(const std::uint32_t* begin, const std::uint32_t* end) {
  return std::uint32_t(std::find_if(begin, end, [](std::uint32_t r) { return (r & gridref::kSphereBit) != 0; }) -
                       begin);
}

// The references leaf [begin, end) takes once padded: one more when its triangle run is odd.
inline std::uint32_t pairedSize(const std::uint32_t* begin, const std::uint32_t* end) {
  return std::uint32_t(end - begin) + (triangleRun(begin, end) & 1);
}

// Copies leaf [begin, end) (key order) to dst, pairedSize() references: an odd triangle run gets
// its last triangle a second time, right after it, so the order stays ascending. Testing a
// triangle twice cannot change a query's answer; it replaces a scalar test and the branch that
// chose it.
inline void copyPairedLeaf(const std::uint32_t* begin, const std::uint32_t* end, std::uint32_t* dst) {
  const std::uint32_t triangles = triangleRun(begin, end);
  dst = std::copy(begin, begin + triangles, dst);
  if (triangles & 1) *dst++ = begin[triangles - 1];
  std::copy(begin + triangles, end, dst);
}

}  // namespace raygrid
