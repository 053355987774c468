// Counters of what intersection really did, kept per thread and merged for --stats.
// Counting is optional: pass nullptr where the cost of counting is not wanted.
#pragma once

#include <cstdint>

namespace raygrid {

struct TraversalStats {
  std::uint64_t rays = 0;          // intersect/occluded calls
  std::uint64_t cellsVisited = 0;  // grid cells stepped through
  std::uint64_t primTests = 0;     // triangle and sphere tests (planes and outliers included)

  TraversalStats& operator+=(const TraversalStats& o) {
    rays += o.rays;
    cellsVisited += o.cellsVisited;
    primTests += o.primTests;
    return *this;
  }
};

}  // namespace raygrid
