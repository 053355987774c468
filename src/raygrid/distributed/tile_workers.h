// One rank's render threads: each takes work units from a source, renders them with the
// renderer's tile API and hands the raw sums on; the source and the sink say where units come
// from and where sums go (rank 0's film, or a queue of messages to rank 0).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <thread>
#include <vector>

#include "raygrid/distributed/rank_report.h"
#include "raygrid/distributed/work_plan.h"
#include "raygrid/render/renderer.h"
#include "raygrid/render/shader.h"

namespace raygrid {

// The threads a rank renders with: --threads, or with 0 the cores it may run on (a launcher
// that binds ranks to cores gives each rank fewer than the machine has).
int rankThreads(int requested);

class TileWorkers {
 public:
  // Blocks until there is a unit to render; nullopt when there will be none.
  using NextUnit = std::function<std::optional<int>()>;
  // Called from the worker thread for every unit rendered to the end (not for cancelled ones).
  using UnitDone = std::function<void(int unit, const Renderer::TileSums& sums, std::uint64_t rays)>;

  TileWorkers(Renderer& renderer, const World& world, const Camera& camera, const WorkPlan& plan, int threads,
              NextUnit next, UnitDone done);
  ~TileWorkers() { join(); }
  TileWorkers(const TileWorkers&) = delete;
  TileWorkers& operator=(const TileWorkers&) = delete;

  void join();
  RankReport report() const;  // after join()

 private:
  // Per thread, on cache lines of its own: the counters change on every ray.
  struct alignas(64) ThreadCounters {
    RenderStats stats;
    std::uint64_t units = 0;
    double busySeconds = 0;
  };
  void work(ThreadCounters& counters);

  Renderer& m_renderer;
  Shader m_shader;
  Camera m_camera;
  WorkPlan m_plan;
  NextUnit m_next;
  UnitDone m_done;
  std::vector<ThreadCounters> m_counters;
  std::vector<std::thread> m_threads;
};

}  // namespace raygrid
