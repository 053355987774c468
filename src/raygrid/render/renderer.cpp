#include "raygrid/render/renderer.h"

#include <algorithm>
#include <chrono>

#include "raygrid/math/sampling.h"
#include "raygrid/render/aov.h"
#include "raygrid/render/gaussian_filter.h"
#include "raygrid/render/shader.h"

namespace raygrid {

namespace {

// Passes of 1, 1, 2, 4, 8, … samples per pixel: a complete rough image comes first, and every
// later pass doubles what is there, so the display refines at an even pace.
std::vector<int> passBoundaries(int spp) {
  std::vector<int> b{0};
  int next = 1;
  while (b.back() < spp) {
    b.push_back(std::min(spp, next));
    next = b.size() == 2 ? 2 : next * 2;
  }
  return b;
}

}  // namespace

Renderer::Renderer(const World& world, RenderSettings settings)
    : m_world(&world), m_settings(settings), m_film(std::make_unique<Film>(settings.width, settings.height)) {}

Renderer::~Renderer() { stop(); }

void Renderer::setWorld(const World& world) {
  std::lock_guard lock(m_controlMutex);
  joinWorker();
  m_world = &world;
}

void Renderer::render(const Camera& camera) {
  std::lock_guard lock(m_controlMutex);
  joinWorker();
  prepareFrame(camera);
  runPasses();
}

void Renderer::prepareFrame(const Camera& camera) {
  m_camera = camera;
  if (m_film->width() != m_settings.width || m_film->height() != m_settings.height)
    m_film = std::make_unique<Film>(m_settings.width, m_settings.height);
  else
    m_film->clear();
  m_cancel = false;
  m_paused = false;
  resetProgress();
}

void Renderer::start(const Camera& camera) { restart(camera, m_settings); }

void Renderer::restart(const Camera& camera) { restart(camera, m_settings); }

void Renderer::restart(const Camera& camera, const RenderSettings& settings) {
  std::lock_guard lock(m_controlMutex);
  cancel();      // workers drop their queues at the next ray
  joinWorker();  // after this nothing of the old frame can reach the film
  m_settings = settings;
  prepareFrame(camera);
  launch();
}

void Renderer::stop() {
  std::lock_guard lock(m_controlMutex);
  cancel();
  joinWorker();
  m_paused = false;
}

void Renderer::wait() {
  std::lock_guard lock(m_controlMutex);
  joinWorker();
}

void Renderer::cancel() {
  std::lock_guard lock(m_pauseMutex);  // so that a paused worker cannot miss the wake-up
  m_cancel = true;
  m_pauseCv.notify_all();
}

void Renderer::pause() { m_paused = true; }

void Renderer::resume() {
  std::lock_guard lock(m_pauseMutex);
  m_paused = false;
  m_pauseCv.notify_all();
}

void Renderer::waitWhilePaused() {
  if (!m_paused.load()) return;
  std::unique_lock lock(m_pauseMutex);
  m_pauseCv.wait(lock, [this] { return !m_paused.load() || cancelled(); });
}

void Renderer::launch() {
  m_worker = std::thread([this] { runPasses(); });
}

void Renderer::joinWorker() {
  if (m_worker.joinable()) m_worker.join();
}

RenderProgress Renderer::progress() const {
  RenderProgress p;
  p.samplesDone = m_samplesDone.load();
  const int spp = isSingleRayAov(m_settings.aov) ? 1 : std::max(1, m_settings.spp);
  p.samplesTotal = std::uint64_t(m_film->width()) * m_film->height() * std::uint64_t(spp);
  p.raysTraced = m_raysTraced.load();
  p.passesDone = m_passesDone.load();
  p.passesTotal = int(passBoundaries(spp).size()) - 1;
  p.finished = m_finished.load();
  p.generation = m_generation.load();
  return p;
}

RenderStats Renderer::stats() const {
  std::lock_guard lock(m_statsMutex);
  return m_stats;
}

void Renderer::resetProgress() {
  ++m_generation;
  m_samplesDone = 0;
  m_raysTraced = 0;
  m_passesDone = 0;
  m_finished = false;
  std::lock_guard lock(m_statsMutex);
  m_stats = {};
}

void Renderer::runPasses() {
  const auto t0 = std::chrono::steady_clock::now();
  const int spp = isSingleRayAov(m_settings.aov) ? 1 : std::max(1, m_settings.spp);
  const std::vector<int> bounds = passBoundaries(spp);
  const int tiles = m_film->tileCount();
  const int workers =
      std::max(1, std::min(tiles, m_settings.threads > 0 ? m_settings.threads
                                                         : int(std::max(1u, std::thread::hardware_concurrency()))));
  // One cache line (or more) per worker: the counters change on every ray, and neighbours
  // sharing a line would make the cores fight over it.
  struct alignas(64) WorkerStats {
    RenderStats stats;
  };
  std::vector<WorkerStats> perWorker(static_cast<std::size_t>(workers));
  const Shader shader(*m_world, m_settings, pixelFootprint(m_camera, spp));
  for (std::size_t p = 0; p + 1 < bounds.size() && !cancelled(); ++p) {
    const Pass pass{bounds[p], bounds[p + 1]};
    // Workers take tiles from a shared counter; a pass ends when all have joined, so every
    // pixel's sums are added in sample order whatever thread renders it: the image does not
    // depend on the thread count. Plain threads keep every synchronization visible to TSan.
    std::atomic<int> nextTile{0};
    auto work = [&](RenderStats& stats) {
      for (int t = nextTile.fetch_add(1); t < tiles && !cancelled(); t = nextTile.fetch_add(1)) {
        waitWhilePaused();
        const std::uint64_t before = stats.totalRays();
        renderTile(t, pass, shader, stats);
        m_raysTraced += stats.totalRays() - before;
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < workers; ++i) pool.emplace_back(work, std::ref(perWorker[std::size_t(i)].stats));
    work(perWorker[0].stats);
    for (auto& t : pool) t.join();
    if (!cancelled()) ++m_passesDone;
  }
  RenderStats total;
  for (const auto& w : perWorker) total += w.stats;
  total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::lock_guard lock(m_statsMutex);
    m_stats = total;
  }
  if (!cancelled()) m_finished = true;
}

void Renderer::renderTile(int tileIndex, const Pass& pass, const Shader& shader, RenderStats& stats) {
  const Film& film = *m_film;
  const int x0 = (tileIndex % film.tilesX()) * Film::kTileSize;
  const int y0 = (tileIndex / film.tilesX()) * Film::kTileSize;
  const int w = std::min(Film::kTileSize, film.width() - x0);
  const int h = std::min(Film::kTileSize, film.height() - y0);
  Color colour[Film::kTileSize * Film::kTileSize] = {};
  double weight[Film::kTileSize * Film::kTileSize] = {};

  const GaussianFilter filter{m_settings.filterRadius, m_settings.filterSigma};
  const auto spp = std::uint32_t(isSingleRayAov(m_settings.aov) ? 1 : std::max(1, m_settings.spp));
  RayQueue queue;
  for (int ly = 0; ly < h; ++ly) {
    for (int lx = 0; lx < w; ++lx) {
      const int x = x0 + lx, y = y0 + ly;
      const auto pixel = std::uint32_t(y * film.width() + x);
      const std::uint64_t pixelKey = mix64(m_settings.seed ^ mix64(pixel));
      const int local = ly * w + lx;
      for (int s = pass.firstSample; s < pass.endSample; ++s) {
        if (cancelled()) return;  // drop the tile: its partial sums never reach the film
        QueuedRay eye;
        eye.rng = RandomStream::make(m_settings.seed, pixel, std::uint32_t(s), 0);
        eye.pixelKey = pixelKey;
        eye.pixel = std::uint32_t(local);
        eye.sample = std::uint32_t(s);
        // One sample per pixel means no antialiasing: the pixel centre, weight one.
        Vec2 offset{0, 0};
        if (spp > 1) {
          const std::uint32_t stratum = permuteIndex(std::uint32_t(s), spp, pixelKey);
          offset = filter.offset(stratified2D(stratum, spp, eye.rng.uniform(0), eye.rng.uniform(1)));
        }
        const double fw = spp > 1 ? filter.weight(offset) : 1.0;
        eye.ray = m_camera.hasLens() ? m_camera.ray(x + 0.5 + offset.x, y + 0.5 + offset.y,
                                                    lensSample(eye.rng, std::uint32_t(s), spp, pixelKey))
                                     : m_camera.ray(x + 0.5 + offset.x, y + 0.5 + offset.y);
        eye.weight = Color(fw);
        eye.kind = RayKind::Eye;

        Color sum;
        if (isSingleRayAov(m_settings.aov)) [[unlikely]] {
          sum = aovSample(*m_world, eye.ray, m_settings.aov, stats);
        } else {
          const double cutoff = m_settings.minWeight * fw;
          queue.push(eye);
          while (!queue.empty()) {
            if (cancelled()) {
              queue.clear();
              return;
            }
            shader.process(queue.pop(), queue, sum, cutoff, stats);
          }
        }
        colour[local] += sum;
        weight[local] += fw;
      }
    }
  }
  if (cancelled()) return;
  m_film->commitTile(tileIndex, colour, weight);
  m_samplesDone += std::uint64_t(w) * h * std::uint64_t(pass.endSample - pass.firstSample);
}

}  // namespace raygrid
