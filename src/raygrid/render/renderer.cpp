#include "raygrid/render/renderer.h"

#include <algorithm>
#include <chrono>
#include <new>
#include <span>

#include "raygrid/math/sampling.h"
#include "raygrid/render/aov.h"
#include "raygrid/render/gaussian_filter.h"
#include "raygrid/render/shader.h"

namespace raygrid {

// Passes of 1, 1, 2, 4, 8, … samples per pixel: a complete rough image comes first, and every
// later pass doubles what is there, so the display refines at an even pace.
std::vector<int> Renderer::passBoundaries(int spp) {
  std::vector<int> b{0};
  int next = 1;
  while (b.back() < spp) {
    b.push_back(std::min(spp, next));
    next = b.size() == 2 ? 2 : next * 2;
  }
  return b;
}

namespace {

// Packets are square blocks of pixels, one ray each: 4×4 fill Grid::kWidePacketSize lanes and
// divide Film::kTileSize, so a tile holds whole blocks but at its clipped edges.
constexpr int kPacketSide = 4;
static_assert(kPacketSide * kPacketSide == Grid::kWidePacketSize && Film::kTileSize % kPacketSide == 0);

// Block sizes of the coarse passes, coarsest first; each divides Film::kTileSize.
constexpr int kPreviewBlocks[] = {8, 4, 2};
static_assert(Film::kTileSize % 8 == 0);

// Every output gets the coarse passes: the colour shaded, a single-ray AOV its own values.
bool usesPreviews(const RenderSettings& s) { return s.previewPasses; }
// Shaded colour's coarse passes are the first full pass's samples of a lattice of pixels, so that
// they cost the full pass nothing; a single-ray AOV's are rays of their own (as cheap as they are).
bool latticePreviews(const RenderSettings& s) { return usesPreviews(s) && !isSingleRayAov(s.aov); }

// The preview rays' own streams, apart from every sample's (sample indices stay far below).
constexpr std::uint32_t kPreviewSample = 0xFFFFFF00u;

// A block's ray trees, level by level: every ray its queues hold that no packet has been offered
// yet goes into one of up to 16, shadow rays per light and the other kinds together, both per
// direction octant (a packet walk takes one octant; mixed ones go ray by ray): shadow rays to
// Shader::answerShadows, the others to World::intersect16. Fewer than kMinSecondaryPacket other
// rays of an octant are left to be traced alone (1 to 5 measure the same: docs/performance.md).
class BlockPackets {
 public:
  static constexpr int kMinSecondaryPacket = 3;

  BlockPackets(const World& world, const Shader& shader)
      : m_world(world), m_shader(shader), m_shadows(world.lights().size() * kOctants) {}

  // Offers every ray of queues [0, count) not yet offered to a packet and answers the packets.
  void offer(RayQueue* queues, int count, RenderStats& stats) {
    for (int k = 0; k < count; ++k) {
      for (QueuedRay* r = queues[k].unoffered(); r != queues[k].end(); ++r) {
        if (r->kind == RayKind::Shadow) {
          if (r->shadowAnswer >= 0) continue;  // answered where it was sampled
          Packet& p = m_shadows[std::size_t(r->light) * kOctants + octant(r->ray.dir)];
          p.ray[p.n++] = r;
          if (p.n == kLanes) answerShadows(p, stats);
        } else {
          Packet& p = m_secondary[octant(r->ray.dir)];
          p.ray[p.n++] = r;
          if (p.n == kLanes) trace(p, stats);
        }
      }
      queues[k].markOffered();
    }
    for (Packet& p : m_shadows)
      if (p.n > 0) answerShadows(p, stats);
    for (Packet& p : m_secondary) {
      if (p.n >= kMinSecondaryPacket) trace(p, stats);
      for (int i = 0; i < p.n; ++i) p.ray[i]->packetHit = QueuedRay::kTraceAlone;
      p.n = 0;
    }
  }

  // Processes a ray popped off a queue, with its packet's answer if it has one.
  void process(const QueuedRay& r, RayQueue& q, Color& sum, double cutoff, RenderStats& stats) const {
    if (!answered(r))
      m_shader.process(r, q, sum, cutoff, stats);
    else
      m_shader.processTraced(r, hitOf(r), q, sum, cutoff, stats);
  }

  // A ray to be shaded with its packet's answer (not a shadow ray, not one traced alone): its hit or null.
  bool answered(const QueuedRay& r) const { return r.kind != RayKind::Shadow && r.packetHit != QueuedRay::kTraceAlone; }
  const Hit* hitOf(const QueuedRay& r) const { return r.packetHit >= 0 ? &m_hits[std::size_t(r.packetHit)] : nullptr; }

  // The block's trees are done: their hits are no longer needed.
  void clear() { m_hits.clear(); }

 private:
  static constexpr int kLanes = Grid::kWidePacketSize;
  static constexpr int kOctants = 8;
  struct Packet {
    int n = 0;
    QueuedRay* ray[kLanes];
  };

  static std::size_t octant(const Vec3& d) { return std::size_t((d.x < 0) | (d.y < 0) << 1 | (d.z < 0) << 2); }

  void answerShadows(Packet& p, RenderStats& stats) {
    m_shader.answerShadows(p.ray, p.n, stats);
    p.n = 0;
  }

  void trace(Packet& p, RenderStats& stats) {
    Ray rays[kLanes];
    double tmax[kLanes];
    for (int i = 0; i < p.n; ++i) {
      rays[i] = p.ray[i]->ray;
      tmax[i] = p.ray[i]->tmax;
    }
    Hit hits[kLanes];
    const unsigned hit = m_world.intersect16(rays, tmax, (1u << p.n) - 1, hits, &stats.traversal);
    for (int i = 0; i < p.n; ++i) {
      if (hit >> i & 1) {
        p.ray[i]->packetHit = std::int32_t(m_hits.size());
        m_hits.push_back(hits[i]);
      } else {
        p.ray[i]->packetHit = QueuedRay::kPacketMiss;
      }
    }
    p.n = 0;
  }

  const World& m_world;
  const Shader& m_shader;
  std::vector<Packet> m_shadows;  // per light and octant
  Packet m_secondary[kOctants];   // per octant
  std::vector<Hit> m_hits;        // indexed by QueuedRay::packetHit
};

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
  if (usesPreviews(m_settings)) m_film->enablePreviews();
  if (latticePreviews(m_settings)) m_latticeColour.resize(std::size_t(m_settings.width) * m_settings.height);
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

int Renderer::samplesPerPixel(const RenderSettings& settings) {
  return isSingleRayAov(settings.aov) ? 1 : std::max(1, settings.spp);
}

RenderProgress Renderer::progress() const {
  RenderProgress p;
  p.samplesDone = m_samplesDone.load();
  const int spp = samplesPerPixel(m_settings);
  p.samplesTotal = std::uint64_t(m_film->width()) * m_film->height() * std::uint64_t(spp);
  p.raysTraced = m_raysTraced.load();
  p.passesDone = m_passesDone.load();
  p.passesTotal = int(passBoundaries(spp).size()) - 1;
  p.finished = m_finished.load();
  p.generation = m_generation.load();
  p.previewsDone = m_previewsDone.load();
  p.previewsTotal = usesPreviews(m_settings) ? int(std::size(kPreviewBlocks)) : 0;
  p.firstPictureMs = m_firstPictureMs.load();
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
  m_previewsDone = 0;
  m_firstPictureMs = -1;
  m_frameStart = std::chrono::steady_clock::now();
  m_finished = false;
  std::lock_guard lock(m_statsMutex);
  m_stats = {};
}

void Renderer::runPasses() {
  const auto t0 = std::chrono::steady_clock::now();
  const int spp = samplesPerPixel(m_settings);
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
  // Workers take tiles from a shared counter; a pass ends when all have joined, so every
  // pixel's sums are added in sample order whatever thread renders it: the image does not
  // depend on the thread count. Plain threads keep every synchronization visible to TSan.
  auto onEveryTile = [&](auto&& renderOne) {
    std::atomic<int> nextTile{0};
    auto work = [&](RenderStats& stats) {
      for (int t = nextTile.fetch_add(1); t < tiles && !cancelled(); t = nextTile.fetch_add(1)) {
        waitWhilePaused();
        const std::uint64_t before = stats.totalRays();
        renderOne(t, stats);
        m_raysTraced += stats.totalRays() - before;
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < workers; ++i) pool.emplace_back(work, std::ref(perWorker[std::size_t(i)].stats));
    work(perWorker[0].stats);
    for (auto& t : pool) t.join();
  };
  if (usesPreviews(m_settings))
    for (const int block : kPreviewBlocks) {
      if (cancelled()) break;
      onEveryTile([&](int t, RenderStats& stats) {
        if (latticePreviews(m_settings))
          renderLatticePreviewTile(t, block, shader, stats);
        else
          renderPreviewTile(t, block, shader, stats);
      });
      if (cancelled()) break;
      ++m_previewsDone;
      notePicture();
    }
  for (std::size_t p = 0; p + 1 < bounds.size() && !cancelled(); ++p) {
    const Pass pass{bounds[p], bounds[p + 1]};
    // After the coarse passes, the first pass renders the pixels they left: off the step-2 lattice.
    const PixelSubset subset = p == 0 && latticePreviews(m_settings) ? PixelSubset{1, true} : PixelSubset{};
    onEveryTile([&](int t, RenderStats& stats) { renderTile(t, pass, shader, stats, subset); });
    if (cancelled()) break;
    ++m_passesDone;
    notePicture();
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

void Renderer::notePicture() {
  if (m_firstPictureMs.load() >= 0) return;
  m_firstPictureMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - m_frameStart).count();
}

void Renderer::renderPreviewTile(int tileIndex, int block, const Shader& shader, RenderStats& stats) {
  const Film& film = *m_film;
  const int x0 = (tileIndex % film.tilesX()) * Film::kTileSize;
  const int y0 = (tileIndex / film.tilesX()) * Film::kTileSize;
  const int w = std::min(Film::kTileSize, film.width() - x0);
  const int h = std::min(Film::kTileSize, film.height() - y0);
  Color colour[Film::kTileSize * Film::kTileSize];
  RayQueue queue;
  for (int by = 0; by < h; by += block) {
    for (int bx = 0; bx < w; bx += block) {
      if (cancelled()) return;
      const int bw = std::min(block, w - bx), bh = std::min(block, h - by);
      // The pixel at the block's centre (its top-left one of the middle four) keys the streams.
      const int px = x0 + bx + (bw - 1) / 2, py = y0 + by + (bh - 1) / 2;
      const auto pixel = std::uint32_t(py * film.width() + px);
      QueuedRay eye;
      eye.rng = RandomStream::make(m_settings.seed, pixel, kPreviewSample + std::uint32_t(block), 0);
      eye.pixelKey = mix64(m_settings.seed ^ mix64(pixel));
      eye.ray = m_camera.ray(x0 + bx + 0.5 * bw, y0 + by + 0.5 * bh);
      eye.weight = Color(1.0);
      Color sum;
      if (isSingleRayAov(m_settings.aov)) {
        sum = aovSample(*m_world, eye.ray, m_settings.aov, stats);  // the map, not the shaded colour
      } else {
        queue.push(eye);
        while (!queue.empty()) {
          if (cancelled()) return;
          shader.process(queue.pop(), queue, sum, m_settings.minWeight, stats);
        }
      }
      for (int y = by; y < by + bh; ++y)
        for (int x = bx; x < bx + bw; ++x) colour[y * w + x] = sum;
    }
  }
  if (cancelled()) return;
  m_film->commitPreview(tileIndex, colour);
}

void Renderer::renderTile(int tileIndex, const Pass& pass, const Shader& shader, RenderStats& stats,
                          PixelSubset subset) {
  auto render = [&](TileSums& sums) {
    if (!renderTileSums(m_camera, tileIndex, pass.firstSample, pass.endSample, shader, sums, stats, subset)) return;
    m_film->commitTile(tileIndex, sums.colour, sums.weight);
    m_samplesDone +=
        std::uint64_t(subset.count(sums.width, sums.height)) * std::uint64_t(pass.endSample - pass.firstSample);
  };
  if (isSingleRayAov(m_settings.aov)) {
    // A single-ray AOV writes every sum (renderTileSums): one unzeroed set per thread serves.
    static thread_local TileSums scratch;
    render(scratch);
  } else {
    TileSums sums;  // other tiles add onto zeros
    render(sums);
  }
}

void Renderer::renderLatticePreviewTile(int tileIndex, int block, const Shader& shader, RenderStats& stats) {
  // The lattice's pixels of a coarser pass were rendered already: only the new ones here.
  const PixelSubset subset{block, block != kPreviewBlocks[0]};
  TileSums sums;
  if (!renderTileSums(m_camera, tileIndex, 0, 1, shader, sums, stats, subset)) return;
  m_film->commitTile(tileIndex, sums.colour, sums.weight);
  const Film& film = *m_film;
  const int x0 = (tileIndex % film.tilesX()) * Film::kTileSize;
  const int y0 = (tileIndex / film.tilesX()) * Film::kTileSize;
  const int w = sums.width, h = sums.height;
  std::uint64_t pixels = 0;
  for (int ly = 0; ly < h; ++ly)
    for (int lx = 0; lx < w; ++lx)
      if (subset.contains(lx, ly)) {
        const int local = ly * w + lx;
        m_latticeColour[std::size_t(y0 + ly) * std::size_t(film.width()) + std::size_t(x0 + lx)] =
            sums.colour[local] / sums.weight[local];
        ++pixels;
      }
  m_samplesDone += pixels;
  // Every pixel shows its nearest lattice pixel in the tile (the tile holds the lattice's first
  // row and column: the tile size is a multiple of the block).
  static_assert(Film::kTileSize % kPreviewBlocks[0] == 0);
  const int lastX = (w - 1) / block * block, lastY = (h - 1) / block * block;
  Color colour[Film::kTileSize * Film::kTileSize];
  for (int ly = 0; ly < h; ++ly) {
    const int ny = std::min(lastY, (ly + block / 2) / block * block);
    for (int lx = 0; lx < w; ++lx) {
      const int nx = std::min(lastX, (lx + block / 2) / block * block);
      colour[ly * w + lx] = m_latticeColour[std::size_t(y0 + ny) * std::size_t(film.width()) + std::size_t(x0 + nx)];
    }
  }
  if (cancelled()) return;
  m_film->commitPreview(tileIndex, colour);
}

bool Renderer::renderTileSums(const Camera& camera, int tileIndex, int firstSample, int endSample, const Shader& shader,
                              TileSums& sums, RenderStats& stats, PixelSubset subset) const {
  const Film& film = *m_film;
  const int x0 = (tileIndex % film.tilesX()) * Film::kTileSize;
  const int y0 = (tileIndex / film.tilesX()) * Film::kTileSize;
  const int w = std::min(Film::kTileSize, film.width() - x0);
  const int h = std::min(Film::kTileSize, film.height() - y0);
  sums.width = w;
  sums.height = h;
  Color* colour = sums.colour;
  double* weight = sums.weight;

  const int samples = endSample - firstSample;
  if (isSingleRayAov(m_settings.aov)) {
    // One pixel-centre ray each, nothing to sample or shade: no random stream, no queue.
    const Aov aov = m_settings.aov;
    // Every pixel of the tile is written once: its sums are stored whatever `sums` held (renderTile
    // leaves them unzeroed here), summed from zero as before, so the same bits.
    auto add = [&](int local, const Color& value) {
      Color c{};
      double wt = 0;
      for (int s = 0; s < samples; ++s) {
        c += value;
        wt += 1;
      }
      colour[local] = c;
      weight[local] = wt;
    };
    if (aov == Aov::Depth && m_settings.packets) {
      // 4×4 blocks through the 16-ray kernel (the counts of cells and tests stay ray by ray).
      for (int by = 0; by < h; by += kPacketSide) {
        if (cancelled()) return false;
        for (int bx = 0; bx < w; bx += kPacketSide) {
          // The lanes of the block's pixels are written below and only they are read (`valid`),
          // as with tmax; a plain Ray array would zero all 768 bytes first.
          union Lanes {
            Ray rays[Grid::kWidePacketSize];
            Lanes() {}
          } lanes;
          Ray* rays = lanes.rays;
          double tmax[Grid::kWidePacketSize];
          int local[Grid::kWidePacketSize];
          double fx[Grid::kWidePacketSize], fy[Grid::kWidePacketSize];
          int n = 0;
          for (int ly = by; ly < std::min(h, by + kPacketSide); ++ly)
            for (int lx = bx; lx < std::min(w, bx + kPacketSide); ++lx) {
              // Camera::pixelCentreRay's points, the block's rays at once.
              fx[n] = x0 + lx + 0.5;
              fy[n] = y0 + ly + 0.5;
              tmax[n] = kInfinity;
              local[n++] = ly * w + lx;
            }
          camera.rays(fx, fy, n, rays);
          Hit hits[Grid::kWidePacketSize];
          const unsigned hit = m_world->intersect16(rays, tmax, (1u << n) - 1, hits, &stats.traversal);
          stats.rays[int(RayKind::Eye)] += std::uint64_t(n);
          for (int k = 0; k < n; ++k) add(local[k], Color(hit >> k & 1 ? hits[k].t : kInfinity));
        }
      }
      return !cancelled();
    }
    for (int ly = 0; ly < h; ++ly) {
      if (cancelled()) return false;
      // The row's rays first, in a loop of their own: their square roots and divisions then
      // overlap instead of each waiting behind the previous pixel's walk.
      Ray row[Film::kTileSize];
      for (int lx = 0; lx < w; ++lx) row[lx] = camera.pixelCentreRay(x0 + lx, y0 + ly);
      for (int lx = 0; lx < w; ++lx) add(ly * w + lx, aovSample(*m_world, row[lx], aov, stats));
    }
    return !cancelled();
  }

  const GaussianFilter filter{m_settings.filterRadius, m_settings.filterSigma};
  const auto spp = std::uint32_t(std::max(1, m_settings.spp));
  // Sample s of tile pixel (lx, ly): its eye ray and filter weight.
  auto eyeRay = [&](int lx, int ly, int s, double& fw) {
    const int x = x0 + lx, y = y0 + ly;
    const auto pixel = std::uint32_t(y * film.width() + x);
    QueuedRay eye;
    eye.rng = RandomStream::make(m_settings.seed, pixel, std::uint32_t(s), 0);
    eye.pixelKey = mix64(m_settings.seed ^ mix64(pixel));
    eye.pixel = std::uint32_t(ly * w + lx);
    eye.sample = std::uint32_t(s);
    // One sample per pixel means no antialiasing: the pixel centre, weight one.
    Vec2 offset{0, 0};
    if (spp > 1) {
      const std::uint32_t stratum = permuteIndex(std::uint32_t(s), spp, eye.pixelKey);
      offset = filter.offset(stratified2D(stratum, spp, eye.rng.uniform(0), eye.rng.uniform(1)));
    }
    fw = spp > 1 ? filter.weight(offset) : 1.0;
    eye.ray = camera.hasLens() ? camera.ray(x + 0.5 + offset.x, y + 0.5 + offset.y,
                                            lensSample(eye.rng, std::uint32_t(s), spp, eye.pixelKey))
                               : camera.ray(x + 0.5 + offset.x, y + 0.5 + offset.y);
    eye.weight = Color(fw);
    eye.kind = RayKind::Eye;
    return eye;
  };
  // Pops a ray tree to its end; false when cancelled (the tile is then dropped).
  auto drain = [&](RayQueue& queue, Color& sum, double cutoff) {
    while (!queue.empty()) {
      if (cancelled()) {
        queue.clear();
        return false;
      }
      shader.process(queue.pop(), queue, sum, cutoff, stats);
    }
    return true;
  };

  if (m_settings.packets) {
    // Sample by sample, 4×4 pixels at a time: their eye rays in one packet, then their trees
    // level by level (BlockPackets): each pixel's queue is popped while the ray at its head has
    // its answer, and when every queue is empty or waits, the rays they hold go as packets. A
    // pixel's rays are processed in the same order as without packets, so the image is the
    // same bytes.
    constexpr int kLanes = Grid::kWidePacketSize;
    static_assert(kPacketSide * kPacketSide == kLanes);
    RayQueue queues[kLanes];
    BlockPackets packets(*m_world, shader);
    // Hits shaded together, their lights sampled in lanes (Shader::processTracedInLanes).
    const bool inLanes = shader.lightsInLanes();
    auto shadeInLanes = [&](const Shader::TracedRay* traced, int count) {
      for (int first = 0; first < count; first += Shader::kLaneBatch)
        shader.processTracedInLanes(traced + first, std::min(Shader::kLaneBatch, count - first), stats);
    };
    // The subset as lattices of one step and an offset each: its own, or without the coarser one
    // the three of twice its step that make up the rest, so that every packet is a full 4×4
    // block of one lattice (its pixels `step` apart).
    struct Lattice {
      int step, x, y;
    };
    const int st = subset.step;
    const Lattice own[] = {{st, 0, 0}}, rest[] = {{2 * st, st, 0}, {2 * st, 0, st}, {2 * st, st, st}};
    const std::span<const Lattice> lattices = subset.skipCoarser ? std::span<const Lattice>(rest) : own;
    for (int s = firstSample; s < endSample; ++s) {
      for (const Lattice& lattice : lattices) {
        const int step = lattice.step, side = kPacketSide * step;
        for (int by = lattice.y; by < h; by += side) {
          for (int bx = lattice.x; bx < w; bx += side) {
            if (cancelled()) return false;
            QueuedRay eyes[kLanes];
            Ray rays[kLanes];
            double fw[kLanes], tmax[kLanes];
            int lanes = 0;
            for (int ly = by; ly < std::min(h, by + side); ly += step)
              for (int lx = bx; lx < std::min(w, bx + side); lx += step) {
                eyes[lanes] = eyeRay(lx, ly, s, fw[lanes]);
                rays[lanes] = eyes[lanes].ray;
                tmax[lanes] = kInfinity;
                ++lanes;
              }
            if (lanes == 0) continue;
            Hit hits[kLanes];
            const unsigned hit = m_world->intersect16(rays, tmax, (1u << lanes) - 1, hits, &stats.traversal);
            Color sums[kLanes];
            if (inLanes) {
              Shader::TracedRay traced[kLanes];
              for (int k = 0; k < lanes; ++k)
                traced[k] = {&eyes[k], hit >> k & 1 ? &hits[k] : nullptr, &queues[k], &sums[k],
                             m_settings.minWeight * fw[k]};
              shadeInLanes(traced, lanes);
            } else {
              for (int k = 0; k < lanes; ++k)
                shader.processTraced(eyes[k], hit >> k & 1 ? &hits[k] : nullptr, queues[k], sums[k],
                                     m_settings.minWeight * fw[k], stats);
            }
            for (bool waiting = true; waiting;) {
              packets.offer(queues, lanes, stats);
              waiting = false;
              if (inLanes) {
                // Queue by queue in turn, each one's rays in order: what needs no shading at once,
                // the first ray to shade held, and the held rays (one a queue) shaded together.
                for (;;) {
                  // Copied into as each is held: constructing sixteen first cost more than the copies.
                  union Held {
                    Held() {}
                    QueuedRay at[kLanes];
                  } storage;
                  QueuedRay* held = storage.at;
                  Shader::TracedRay traced[kLanes];
                  int count = 0;
                  for (int k = 0; k < lanes; ++k) {
                    RayQueue& q = queues[k];
                    while (q.headOffered()) {
                      if (cancelled()) return false;  // drop the tile
                      if (q.front().kind == RayKind::Shadow) {
                        // Read in place: a shadow ray pushes nothing.
                        if (!shader.processAnsweredShadow(q.front(), sums[k], stats))
                          packets.process(q.front(), q, sums[k], m_settings.minWeight * fw[k], stats);
                        q.dropFront();
                        continue;
                      }
                      new (&held[count]) QueuedRay(q.pop());
                      const QueuedRay& r = held[count];
                      if (!packets.answered(r)) {
                        packets.process(r, q, sums[k], m_settings.minWeight * fw[k], stats);
                        continue;
                      }
                      traced[count] = {&r, packets.hitOf(r), &q, &sums[k], m_settings.minWeight * fw[k]};
                      ++count;
                      break;
                    }
                  }
                  if (count == 0) break;
                  shadeInLanes(traced, count);
                }
                for (int k = 0; k < lanes; ++k) waiting |= !queues[k].empty();
                continue;
              }
              for (int k = 0; k < lanes; ++k) {
                RayQueue& q = queues[k];
                while (q.headOffered()) {
                  if (cancelled()) return false;  // drop the tile
                  packets.process(q.pop(), q, sums[k], m_settings.minWeight * fw[k], stats);
                }
                waiting |= !q.empty();
              }
            }
            packets.clear();
            for (int k = 0; k < lanes; ++k) {
              colour[eyes[k].pixel] += sums[k];
              weight[eyes[k].pixel] += fw[k];
            }
          }
        }
      }
    }
  } else {
    RayQueue queue;
    for (int ly = 0; ly < h; ++ly) {
      for (int lx = 0; lx < w; ++lx) {
        if (!subset.contains(lx, ly)) continue;
        const int local = ly * w + lx;
        for (int s = firstSample; s < endSample; ++s) {
          if (cancelled()) return false;  // drop the tile: its partial sums never reach the film
          double fw = 1;
          const QueuedRay eye = eyeRay(lx, ly, s, fw);
          Color sum;
          queue.push(eye);
          if (!drain(queue, sum, m_settings.minWeight * fw)) return false;
          colour[local] += sum;
          weight[local] += fw;
        }
      }
    }
  }
  return !cancelled();
}

}  // namespace raygrid
