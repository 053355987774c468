// tbb::parallel_reduce (the functional form) run serially (see blocked_range.h).
#pragma once

#include "tbb/blocked_range.h"

namespace tbb {

template <typename Range, typename Value, typename RealBody, typename Reduction>
Value parallel_reduce(const Range& range, const Value& identity, const RealBody& body, const Reduction& /*join*/) {
  return range.empty() ? identity : body(range, identity);
}

}  // namespace tbb
