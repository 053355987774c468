// Counts of rays by kind and of traversal work, merged from per-thread counters.
// Only what really happened is counted.
#pragma once

#include <cstdint>

#include "raygrid/accel/traversal_stats.h"

namespace raygrid {

enum class RayKind : std::uint8_t { Eye, Shadow, Reflection, Refraction, Glossy, Count };

struct RenderStats {
  std::uint64_t rays[int(RayKind::Count)] = {};
  TraversalStats traversal;
  double seconds = 0;

  std::uint64_t totalRays() const {
    std::uint64_t s = 0;
    for (auto r : rays) s += r;
    return s;
  }
  RenderStats& operator+=(const RenderStats& o) {
    for (int i = 0; i < int(RayKind::Count); ++i) rays[i] += o.rays[i];
    traversal += o.traversal;
    return *this;
  }
};

}  // namespace raygrid
