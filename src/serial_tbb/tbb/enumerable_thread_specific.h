// tbb::enumerable_thread_specific with one thread: at most one element, made on first use (see
// blocked_range.h).
#pragma once

#include <optional>

namespace tbb {

template <typename T>
class enumerable_thread_specific {
 public:
  T& local() {
    if (!m_value) m_value.emplace();
    return *m_value;
  }
  template <typename Function>
  void combine_each(const Function& f) {
    if (m_value) f(*m_value);
  }
  template <typename Function>
  void combine_each(const Function& f) const {
    if (m_value) f(*m_value);
  }

 private:
  std::optional<T> m_value;
};

}  // namespace tbb
