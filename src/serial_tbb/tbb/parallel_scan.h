// tbb::parallel_scan (the functional form) run serially: one final pass (see blocked_range.h).
#pragma once

#include "tbb/blocked_range.h"

namespace tbb {

template <typename Range, typename Value, typename Scan, typename ReverseJoin>
Value parallel_scan(const Range& range, const Value& identity, const Scan& scan, const ReverseJoin& /*join*/) {
  return range.empty() ? identity : scan(range, identity, true);
}

}  // namespace tbb
