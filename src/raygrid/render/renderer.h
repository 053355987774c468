// Renderer: drives the ray queue over the film in passes, on every core, and can be flushed
// and restarted from another thread at any moment (the viewer does so on every move).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "raygrid/accel/world.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/film.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/render_stats.h"

namespace raygrid {

class Shader;

struct RenderProgress {
  std::uint64_t samplesDone = 0;   // eye samples whose ray trees are complete
  std::uint64_t samplesTotal = 0;  // width · height · spp
  std::uint64_t raysTraced = 0;    // rays of every kind so far in this frame (live, per tile)
  int passesDone = 0;
  int passesTotal = 0;
  bool finished = false;  // all passes complete (not set by cancellation)
  int previewsDone = 0;   // coarse passes complete (RenderSettings::previewPasses)
  int previewsTotal = 0;
  double firstPictureMs = -1;    // from the restart to the first complete picture; -1 until then
  std::uint64_t generation = 0;  // increments on every restart
};

// Which of a tile's pixels Renderer::renderTileSums renders (tile-local coordinates): those on the lattice of every
// `step`-th row and column, less, with `skipCoarser`, those on the lattice of twice the step. The coarse passes render
// sample 0 of the pixels of step 8, then 4 and 2 without the coarser ones, and the first full pass the rest (step 1
// without step 2): each pixel still gets each sample once.
struct PixelSubset {
  int step = 1;  // a power of two
  bool skipCoarser = false;
  bool contains(int lx, int ly) const {
    const int on = step - 1, coarser = 2 * step - 1;
    return ((lx | ly) & on) == 0 && !(skipCoarser && ((lx | ly) & coarser) == 0);
  }
  // How many pixels of a w × h tile it holds.
  int count(int w, int h) const {
    const auto along = [](int n, int s) { return (n + s - 1) / s; };
    return along(w, step) * along(h, step) - (skipCoarser ? along(w, 2 * step) * along(h, 2 * step) : 0);
  }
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
  // Holds the workers at their next tile (the film keeps what is done) and lets them go on;
  // a restart or stop also ends a pause.
  void pause();
  void resume();
  bool paused() const { return m_paused.load(); }
  bool cancelled() const { return m_cancel.load(std::memory_order_relaxed); }

  void setWorld(const World& world);  // only while stopped
  const RenderSettings& settings() const { return m_settings; }

  RenderProgress progress() const;
  // The film normalized by the weight of finished samples (black where none yet).
  Image snapshot() const { return m_film->resolve(); }
  // The same into `out`, dividing again only the tiles changed since the last call: for one
  // reader that keeps its picture (the viewer), on the thread that restarts the renderer.
  void updateSnapshot(Image& out) const { m_film->resolveChanged(out); }
  const Film& film() const { return *m_film; }
  RenderStats stats() const;

  // The distributed renderer's unit of work: samples [firstSample, endSample) of one tile as raw
  // tile-local sums (x + y·tileW), exactly what a pass would add to the film for it, left for the
  // caller to commit. Safe from many threads at once; false if the renderer was cancelled meanwhile.
  struct TileSums {
    int width = 0, height = 0;  // the tile's pixels (edge tiles are smaller)
    Color colour[Film::kTileSize * Film::kTileSize] = {};
    double weight[Film::kTileSize * Film::kTileSize] = {};
  };
  // `subset` only for shaded colour (a single-ray AOV renders every pixel).
  bool renderTileSums(const Camera& camera, int tileIndex, int firstSample, int endSample, const Shader& shader,
                      TileSums& sums, RenderStats& stats, PixelSubset subset = {}) const;
  // The first sample of every pass and, last, spp: {0, 1, 2, 4, 8, …, spp}.
  static std::vector<int> passBoundaries(int spp);
  // The samples a pixel gets: spp for colour, one for the single-ray AOVs (depth, counts, normal…).
  static int samplesPerPixel(const RenderSettings& settings);

 private:
  struct Pass {
    int firstSample, endSample;
  };
  void runPasses();
  // Renders samples [pass.firstSample, pass.endSample) of every pixel of one tile and commits
  // them to the film unless the render was cancelled meanwhile.
  // Only the pixels of `subset` (shaded colour only).
  void renderTile(int tileIndex, const Pass& pass, const Shader& shader, RenderStats& stats, PixelSubset subset = {});
  // A coarse pass of a single-ray AOV: one ray through the centre of every block×block square of
  // one tile, its value given to the whole square, committed as the tile's preview unless cancelled.
  void renderPreviewTile(int tileIndex, int block, const Shader& shader, RenderStats& stats);
  // A coarse pass of shaded colour: sample 0 of the tile's pixels on the lattice of step `block`
  // (less the coarser lattice's, done before), committed to the film as the first full pass would
  // commit them, and every pixel shown the colour of the nearest of the lattice's pixels.
  void renderLatticePreviewTile(int tileIndex, int block, const Shader& shader, RenderStats& stats);
  void notePicture();  // a pass (coarse or full) is complete: the picture is whole
  void launch();
  // With the workers joined: sizes the film to the settings and clears it, resets progress.
  void prepareFrame(const Camera& camera);
  void resetProgress();
  void joinWorker();

  const World* m_world;
  RenderSettings m_settings;
  Camera m_camera;
  std::unique_ptr<Film> m_film;
  // The colour of sample 0 of every pixel the coarse passes rendered (film-sized while they run):
  // the finer passes' previews read the coarser passes' pixels from it.
  std::vector<Color> m_latticeColour;
  std::vector<Pass> m_passes;
  void waitWhilePaused();

  std::atomic<bool> m_cancel{false};
  std::atomic<bool> m_paused{false};
  std::mutex m_pauseMutex;
  std::condition_variable m_pauseCv;
  std::atomic<std::uint64_t> m_raysTraced{0};
  std::atomic<std::uint64_t> m_generation{0};
  std::atomic<std::uint64_t> m_samplesDone{0};
  std::atomic<int> m_passesDone{0};
  std::atomic<bool> m_finished{false};
  std::atomic<int> m_previewsDone{0};
  std::atomic<double> m_firstPictureMs{-1};
  std::chrono::steady_clock::time_point m_frameStart;
  std::thread m_worker;
  std::mutex m_controlMutex;  // serializes start/restart/stop from different threads
  mutable std::mutex m_statsMutex;
  RenderStats m_stats;
};

}  // namespace raygrid
