// Renderer: drives the ray queue over the film in passes, on every core, and can be flushed
// and restarted from another thread at any moment (the viewer does so on every move).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "raygrid/accel/world.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/film.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/render_stats.h"

namespace raygrid {

struct RenderProgress {
  std::uint64_t samplesDone = 0;   // eye samples whose ray trees are complete
  std::uint64_t samplesTotal = 0;  // width · height · spp
  int passesDone = 0;
  int passesTotal = 0;
  bool finished = false;     // all passes complete (not set by cancellation)
  std::uint64_t generation = 0;  // increments on every restart
};

class Renderer {
 public:
  // The world must outlive the renderer and must not change while a render runs
  // (stop() first, then setWorld).
  Renderer(const World& world, RenderSettings settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders every pass on the calling thread plus workers and returns when done or cancelled.
  void render(const Camera& camera);

  // Asynchronous use: start() returns at once; restart() flushes the queue, clears the film
  // and queues eye rays for the new camera (and settings); stop() cancels and waits.
  void start(const Camera& camera);
  void restart(const Camera& camera);
  void restart(const Camera& camera, const RenderSettings& settings);
  void stop();
  // Wait for the current asynchronous render to finish all its passes.
  void wait();

  // Cancels the running render (from any thread, e.g. a signal-watching thread).
  void cancel();
  bool cancelled() const { return m_cancel.load(std::memory_order_relaxed); }

  void setWorld(const World& world);  // only while stopped
  const RenderSettings& settings() const { return m_settings; }

  RenderProgress progress() const;
  // The film normalized by the weight of finished samples (black where none yet).
  Image snapshot() const { return m_film->resolve(); }
  const Film& film() const { return *m_film; }
  RenderStats stats() const;

 private:
  struct Job;
  void runPasses(std::uint64_t generation);
  void renderTile(const struct Tile& tile, int pass, std::uint64_t generation, RenderStats& stats);
  void joinWorker();

  const World* m_world;
  RenderSettings m_settings;
  Camera m_camera;
  std::unique_ptr<Film> m_film;
  std::atomic<bool> m_cancel{false};
  std::atomic<std::uint64_t> m_generation{0};
  std::atomic<std::uint64_t> m_samplesDone{0};
  std::atomic<int> m_passesDone{0};
  std::atomic<bool> m_finished{false};
  int m_passesTotal = 0;
  std::thread m_worker;
  mutable std::mutex m_statsMutex;
  RenderStats m_stats;
};

}  // namespace raygrid
