// Leaves laid out for the pair test: each leaf's run of triangles made even by repeating its last
// triangle, so that traversal tests triangles two at a time with no odd one out. Private to accel.
#pragma once

#include <cstdint>
#include <vector>

#include "raygrid/accel/bulk_allocator.h"

namespace raygrid {

// Leaf l is refs[offsets[l], offsets[l + 1]), triangles first (in key order), then spheres. After
// the call every leaf holds an even number of triangle references: a leaf with an odd number gets
// its last triangle a second time, right after it (the order stays ascending). Testing a triangle
// twice cannot change a query's answer; it replaces a scalar test and the branch that chose it.
// Throws std::runtime_error past 2^32 references.
void padTriangleRunsToPairs(BulkVector<std::uint32_t>& offsets, BulkVector<std::uint32_t>& refs);

}  // namespace raygrid
