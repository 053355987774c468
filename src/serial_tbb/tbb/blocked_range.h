// The part of oneTBB's API raygrid uses, run serially on the calling thread: the build path of
// RAYGRID_TBB=OFF, for ThreadSanitizer, which cannot see inside the uninstrumented oneTBB.
#pragma once

#include <cstddef>

namespace tbb {

template <typename Value>
class blocked_range {
 public:
  blocked_range(Value begin, Value end, std::size_t /*grain*/ = 1) : m_begin(begin), m_end(end) {}
  Value begin() const { return m_begin; }
  Value end() const { return m_end; }
  std::size_t size() const { return std::size_t(m_end - m_begin); }
  bool empty() const { return !(m_begin < m_end); }

 private:
  Value m_begin, m_end;
};

}  // namespace tbb
