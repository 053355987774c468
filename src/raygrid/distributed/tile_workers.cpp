#include "raygrid/distributed/tile_workers.h"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <memory>

namespace raygrid {

int rankThreads(int requested) {
  if (requested > 0) return requested;
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return int(std::max(1u, std::thread::hardware_concurrency()));
}

TileWorkers::TileWorkers(Renderer& renderer, const World& world, const Camera& camera, const WorkPlan& plan,
                         int threads, NextUnit next, UnitDone done)
    : m_renderer(renderer),
      m_shader(world, renderer.settings()),
      m_camera(camera),
      m_plan(plan),
      m_next(std::move(next)),
      m_done(std::move(done)),
      m_counters(std::size_t(std::max(1, threads))) {
  for (auto& c : m_counters) m_threads.emplace_back([this, &c] { work(c); });
}

void TileWorkers::join() {
  for (auto& t : m_threads)
    if (t.joinable()) t.join();
}

void TileWorkers::work(ThreadCounters& counters) {
  auto sums = std::make_unique<Renderer::TileSums>();
  for (std::optional<int> index = m_next(); index; index = m_next()) {
    const WorkUnit unit = m_plan.unit(*index);
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t before = counters.stats.totalRays();
    *sums = {};
    const bool finished = m_renderer.renderTileSums(m_camera, unit.tile, unit.firstSample, unit.endSample, m_shader,
                                                    *sums, counters.stats);
    counters.busySeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!finished) continue;  // cancelled: the source says nullopt next
    ++counters.units;
    m_done(*index, *sums, counters.stats.totalRays() - before);
  }
}

RankReport TileWorkers::report() const {
  RankReport r;
  r.threads = int(m_counters.size());
  for (const auto& c : m_counters) {
    r.units += c.units;
    r.stats += c.stats;
    r.busySeconds += c.busySeconds;
  }
  return r;
}

}  // namespace raygrid
