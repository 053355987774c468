// tbb::task_arena that runs its work on the calling thread (see blocked_range.h).
#pragma once

namespace tbb {

class task_arena {
 public:
  explicit task_arena(int /*threads*/ = 0) {}
  template <typename Function>
  auto execute(const Function& f) {
    return f();
  }
};

}  // namespace tbb
