// Progress on stderr: a bar with elapsed time and an ETA from recent throughput on a terminal,
// plain lines (a few per render) when stderr is a file or pipe, nothing when silenced.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>

#include "raygrid/render/renderer.h"

namespace raygrid {

class ProgressReporter {
 public:
  enum class Mode { Silent, Bar, Lines };
  explicit ProgressReporter(Mode mode);
  void update(const RenderProgress& p);
  void finish(const RenderProgress& p);

 private:
  using Clock = std::chrono::steady_clock;
  double etaSeconds(const RenderProgress& p) const;

  Mode m_mode;
  Clock::time_point m_start;
  Clock::time_point m_lastPrint;
  int m_lastDecile = -1;
  // Recent (time, samples) points: the ETA follows current throughput, not the average.
  std::deque<std::pair<Clock::time_point, std::uint64_t>> m_recent;
};

}  // namespace raygrid
