// tbb::parallel_for run serially (see blocked_range.h for why this exists).
#pragma once

#include "tbb/blocked_range.h"

namespace tbb {

template <typename Range, typename Body>
void parallel_for(const Range& range, const Body& body) {
  if (!range.empty()) body(range);
}

template <typename Index, typename Function>
void parallel_for(Index first, Index last, const Function& f) {
  for (Index i = first; i < last; ++i) f(i);
}

}  // namespace tbb
