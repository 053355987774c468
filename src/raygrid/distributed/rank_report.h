// What one rank did for a frame, sent to rank 0 at the end for --stats: its threads, the work
// units it rendered, its rays and traversal counters, and the time its threads spent rendering.
#pragma once

#include <cstdint>
#include <type_traits>

#include "raygrid/render/render_stats.h"

namespace raygrid {

struct RankReport {
  std::int32_t rank = 0;
  std::int32_t threads = 0;
  char host[64] = {};       // where it ran (truncated), for telling the ranks of a cluster apart
  std::uint64_t units = 0;  // work units (one tile, one pass) rendered and delivered
  RenderStats stats;        // rays by kind and traversal work of those units
  double busySeconds = 0;   // summed over the rank's threads: time spent rendering units
};
// Sent between ranks as bytes: every rank runs the same build.
static_assert(std::is_trivially_copyable_v<RankReport>);

}  // namespace raygrid
