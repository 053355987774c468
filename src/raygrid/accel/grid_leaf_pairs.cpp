// Padding the leaves' triangle runs to pairs: a count per leaf, a prefix sum, then a parallel copy.
#include "raygrid/accel/grid_leaf_pairs.h"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "raygrid/accel/grid.h"

namespace raygrid {

namespace {

// Triangles in leaf [begin, end): they come first, so it is the index of the first sphere.
std::uint32_t triangleCount(const std::uint32_t* begin, const std::uint32_t* end) {
  return std::uint32_t(std::find_if(begin, end, [](std::uint32_t r) { return (r & gridref::kSphereBit) != 0; }) -
                       begin);
}

}  // namespace

void padTriangleRunsToPairs(std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& refs) {
  if (offsets.size() < 2) return;
  const std::size_t leaves = offsets.size() - 1;
  std::vector<std::uint32_t> padded(offsets.size());
  std::size_t total = 0;
  for (std::size_t l = 0; l < leaves; ++l) {
    padded[l] = std::uint32_t(total);
    const std::uint32_t n = offsets[l + 1] - offsets[l];
    total += n + (triangleCount(refs.data() + offsets[l], refs.data() + offsets[l + 1]) & 1);
    if (total > 0xffffffffu)
      throw std::runtime_error("grid: more than 2^32 references once leaves are padded to pairs");
  }
  padded[leaves] = std::uint32_t(total);
  if (total == refs.size()) return;
  std::vector<std::uint32_t> out(total);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      const std::uint32_t* begin = refs.data() + offsets[l];
      const std::uint32_t* end = refs.data() + offsets[l + 1];
      const std::uint32_t triangles = triangleCount(begin, end);
      std::uint32_t* dst = out.data() + padded[l];
      dst = std::copy(begin, begin + triangles, dst);
      if (triangles & 1) *dst++ = begin[triangles - 1];
      std::copy(begin + triangles, end, dst);
    }
  });
  offsets = std::move(padded);
  refs = std::move(out);
}

}  // namespace raygrid
