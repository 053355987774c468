#include "raygrid/cli/progress_reporter.h"

#include <cstdio>

#include <fmt/format.h>

namespace raygrid {

namespace {
std::string formatSeconds(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const int total = int(s + 0.5);
  return fmt::format("{:02}:{:02}", total / 60, total % 60);
}
}  // namespace

ProgressReporter::ProgressReporter(Mode mode) : m_mode(mode), m_start(Clock::now()), m_lastPrint(m_start) {}

double ProgressReporter::etaSeconds(const RenderProgress& p) const {
  if (m_recent.size() < 2) return -1;
  const auto& [ta, sa] = m_recent.front();
  const auto& [tb, sb] = m_recent.back();
  const double dt = std::chrono::duration<double>(tb - ta).count();
  if (dt <= 0 || sb <= sa) return -1;
  return double(p.samplesTotal - p.samplesDone) / (double(sb - sa) / dt);
}

void ProgressReporter::update(const RenderProgress& p) {
  if (m_mode == Mode::Silent || p.samplesTotal == 0) return;
  const auto now = Clock::now();
  m_recent.emplace_back(now, p.samplesDone);
  while (m_recent.size() > 2 && now - m_recent.front().first > std::chrono::seconds(3)) m_recent.pop_front();
  const double fraction = double(p.samplesDone) / double(p.samplesTotal);
  const double elapsed = std::chrono::duration<double>(now - m_start).count();
  if (m_mode == Mode::Bar) {
    if (now - m_lastPrint < std::chrono::milliseconds(100) && !p.finished) return;
    m_lastPrint = now;
    constexpr int kWidth = 40;
    const int filled = int(fraction * kWidth);
    fmt::print(stderr, "\r[{}{}] {:5.1f}%  pass {}/{}  elapsed {}  eta {} ", std::string(std::size_t(filled), '#'),
               std::string(std::size_t(kWidth - filled), ' '), fraction * 100, p.passesDone, p.passesTotal,
               formatSeconds(elapsed), formatSeconds(etaSeconds(p)));
    std::fflush(stderr);
  } else {
    const int decile = int(fraction * 10);
    if (decile == m_lastDecile) return;
    m_lastDecile = decile;
    fmt::print(stderr, "progress: {:3.0f}% ({} of {} samples) elapsed {} eta {}\n", fraction * 100, p.samplesDone,
               p.samplesTotal, formatSeconds(elapsed), formatSeconds(etaSeconds(p)));
  }
}

void ProgressReporter::finish(const RenderProgress& p) {
  if (m_mode == Mode::Silent) return;
  update(p);
  if (m_mode == Mode::Bar) fmt::print(stderr, "\n");
}

}  // namespace raygrid
