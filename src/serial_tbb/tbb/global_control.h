// tbb::global_control as a no-op: serially, one thread is the only parallelism (see
// blocked_range.h).
#pragma once

#include <cstddef>

namespace tbb {

class global_control {
 public:
  enum parameter { max_allowed_parallelism, thread_stack_size };
  global_control(parameter, std::size_t) {}
};

}  // namespace tbb
