// Padding the leaves' triangle runs to pairs in place: a count of the repeats, then one pass backwards.
#include "raygrid/accel/grid_leaf_pairs.h"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

#include "raygrid/accel/grid.h"

namespace raygrid {

namespace {

// Triangles in leaf [begin, end): they come first, so it is the index of the first sphere.
std::uint32_t triangleCount(const std::uint32_t* begin, const std::uint32_t* end) {
  return std::uint32_t(std::find_if(begin, end, [](std::uint32_t r) { return (r & gridref::kSphereBit) != 0; }) -
                       begin);
}

}  // namespace

void padTriangleRunsToPairs(BulkVector<std::uint32_t>& offsets, BulkVector<std::uint32_t>& refs) {
  if (offsets.size() < 2) return;
  const std::size_t leaves = offsets.size() - 1;
  // The repeats are counted first, so that the array grows once (in place when the nested level
  // reserved the room, as it does: untouched, reserved memory costs no pages).
  std::size_t pads = 0;
  for (std::size_t l = 0; l < leaves; ++l)
    pads += triangleCount(refs.data() + offsets[l], refs.data() + offsets[l + 1]) & 1;
  if (pads == 0) return;
  const std::size_t oldTotal = refs.size();
  if (oldTotal + pads > 0xffffffffu)
    throw std::runtime_error("grid: more than 2^32 references once leaves are padded to pairs");
  refs.resize(oldTotal + pads);
  // Backwards, each leaf moves right by the repeats of the leaves before it: its destination
  // starts at or after its source and ends where the next leaf's begins, so nothing still to be
  // moved is overwritten. A leaf's start is rewritten once the leaf before it has read it as its end.
  std::uint32_t* base = refs.data();
  std::uint32_t oldEnd = std::uint32_t(oldTotal);
  offsets[leaves] = std::uint32_t(oldTotal + pads);
  for (std::size_t l = leaves; l-- > 0;) {
    const std::uint32_t oldBegin = offsets[l];
    const std::uint32_t triangles = triangleCount(base + oldBegin, base + oldEnd);
    const std::uint32_t repeat = triangles & 1;
    pads -= repeat;
    const std::uint32_t newBegin = oldBegin + std::uint32_t(pads);
    // Spheres first, then the repeat, then the triangles: each lands beyond what is still to be read.
    std::copy_backward(base + oldBegin + triangles, base + oldEnd, base + newBegin + repeat + (oldEnd - oldBegin));
    if (repeat) base[newBegin + triangles] = base[oldBegin + triangles - 1];
    std::copy_backward(base + oldBegin, base + oldBegin + triangles, base + newBegin + triangles);
    offsets[l] = newBegin;
    oldEnd = oldBegin;
  }
}

}  // namespace raygrid
