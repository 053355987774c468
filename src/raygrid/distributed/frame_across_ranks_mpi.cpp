#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <list>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "raygrid/distributed/frame_across_ranks.h"
#include "raygrid/distributed/tile_assembler.h"
#include "raygrid/distributed/tile_workers.h"

namespace raygrid {

namespace {

// Rank 0 to a rank: a unit to render (its index), or stop (1 if the frame was cancelled).
// A rank to rank 0: a rendered unit, and last of all its report.
constexpr int kTagWork = 1, kTagStop = 2, kTagTile = 3, kTagReport = 4;
// Work in flight per thread of a rank, in units of the last pass: the one it renders and two
// asked for ahead, so that a reply late by a whole unit's time (a busy rank 0, a slow network)
// still finds work queued. Counted in samples, so that early passes, whose units are small,
// keep as much work queued as late ones.
constexpr int kUnitsInFlightPerThread = 3;

struct TileHeader {
  std::int32_t unit, width, height, pad;
  std::uint64_t rays;
};
constexpr int kTilePixels = Film::kTileSize * Film::kTileSize;
constexpr std::size_t kMaxTileBytes = sizeof(TileHeader) + kTilePixels * (sizeof(Color) + sizeof(double));
constexpr std::size_t kReceiveBytes = std::max(kMaxTileBytes, sizeof(RankReport));
static_assert(sizeof(Color) == 3 * sizeof(double));

// Header, then the colour sums, then the weight sums, of the tile's pixels only.
std::vector<std::byte> packTile(int unit, const Renderer::TileSums& sums, std::uint64_t rays) {
  const TileHeader header{unit, sums.width, sums.height, 0, rays};
  const std::size_t pixels = std::size_t(sums.width) * sums.height;
  std::vector<std::byte> bytes(sizeof header + pixels * (sizeof(Color) + sizeof(double)));
  std::byte* p = bytes.data();
  std::memcpy(p, &header, sizeof header);
  std::memcpy(p + sizeof header, sums.colour, pixels * sizeof(Color));
  std::memcpy(p + sizeof header + pixels * sizeof(Color), sums.weight, pixels * sizeof(double));
  return bytes;
}

TileHeader unpackTile(const std::byte* p, Renderer::TileSums& sums) {
  TileHeader header;
  std::memcpy(&header, p, sizeof header);
  const std::size_t pixels = std::size_t(header.width) * header.height;
  sums.width = header.width;
  sums.height = header.height;
  std::memcpy(sums.colour, p + sizeof header, pixels * sizeof(Color));
  std::memcpy(sums.weight, p + sizeof header + pixels * sizeof(Color), pixels * sizeof(double));
  return header;
}

// Polling with sleeps that grow while nothing happens: Open MPI's blocking calls spin, and a
// spinning rank would take a core from its own render threads.
class Backoff {
 public:
  void reset() { m_wait = kShortest; }
  std::chrono::microseconds next() {
    const auto w = m_wait;
    m_wait = std::min(kLongest, m_wait * 2);
    return w;
  }

 private:
  static constexpr std::chrono::microseconds kShortest{50}, kLongest{1000};
  std::chrono::microseconds m_wait = kShortest;
};

DistributedFrame renderAsRoot(RankGroup& group, Renderer& renderer, const World& world, const Camera& camera,
                              const FrameProgressHook& onProgress) {
  using Clock = std::chrono::steady_clock;
  const int size = group.size();
  std::vector<int> threads(std::size_t(size), 0);
  int mine = rankThreads(renderer.settings().threads);
  // Also the start line: every rank has built its world.
  MPI_Gather(&mine, 1, MPI_INT, threads.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  const auto t0 = Clock::now();

  const WorkPlan plan(renderer.settings());
  TileAssembler assembler(plan);
  std::mutex mutex;  // guards everything below that rank 0's render threads share
  int nextUnit = 0;
  bool stopHandingOut = false;
  std::uint64_t rays = 0;
  auto take = [&]() -> std::optional<int> {
    std::lock_guard lock(mutex);
    if (stopHandingOut || nextUnit == plan.unitCount()) return std::nullopt;
    return nextUnit++;
  };
  auto add = [&](int unit, const Renderer::TileSums& sums, std::uint64_t unitRays) {
    std::lock_guard lock(mutex);
    assembler.add(unit, sums);
    rays += unitRays;
  };
  auto progress = [&] {
    std::lock_guard lock(mutex);
    RenderProgress p;
    p.samplesDone = assembler.samplesCommitted();
    p.samplesTotal = plan.sampleCount();
    p.raysTraced = rays;
    p.passesDone = assembler.passesComplete();
    p.passesTotal = plan.passCount();
    p.finished = assembler.complete();
    return p;
  };
  TileWorkers local(renderer, world, camera, plan, mine, take, add);

  auto unitSamples = [&](int index) {
    const WorkUnit u = plan.unit(index);
    return std::int64_t(plan.tilePixels(u.tile)) * (u.endSample - u.firstSample);
  };
  const WorkUnit last = plan.unit(plan.unitCount() - 1);
  const std::int64_t lastUnitSamples =
      std::int64_t(Film::kTileSize) * Film::kTileSize * (last.endSample - last.firstSample);
  std::vector<std::int64_t> inFlight(std::size_t(size), 0);
  auto handOut = [&](int rank) {
    const std::int64_t budget = kUnitsInFlightPerThread * threads[std::size_t(rank)] * lastUnitSamples;
    while (inFlight[std::size_t(rank)] < budget) {
      const std::optional<int> unit = take();
      if (!unit) return;
      const std::int32_t index = *unit;
      MPI_Send(&index, 1, MPI_INT32_T, rank, kTagWork, MPI_COMM_WORLD);
      inFlight[std::size_t(rank)] += unitSamples(index);
    }
  };
  for (int r = 1; r < size; ++r) handOut(r);

  DistributedFrame frame;
  frame.ranks.resize(std::size_t(size));
  std::vector<std::byte> received(kReceiveBytes);
  auto sums = std::make_unique<Renderer::TileSums>();
  MPI_Request request = MPI_REQUEST_NULL;
  auto listen = [&] {
    MPI_Irecv(received.data(), int(received.size()), MPI_BYTE, MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &request);
  };
  if (size > 1) listen();
  int reports = 0;
  bool stopSent = false, cancelled = false;
  Backoff backoff;
  auto lastProgress = Clock::now() - std::chrono::seconds(1);
  while (!stopSent || reports < size - 1) {
    int arrived = 0;
    MPI_Status status;
    if (request != MPI_REQUEST_NULL) MPI_Test(&request, &arrived, &status);
    if (arrived) {
      const int from = status.MPI_SOURCE;
      if (status.MPI_TAG == kTagTile) {
        const TileHeader header = unpackTile(received.data(), *sums);
        add(header.unit, *sums, header.rays);
        // Each unit that comes back asks for more.
        inFlight[std::size_t(from)] -= unitSamples(header.unit);
        if (!stopSent) handOut(from);
      } else if (status.MPI_TAG == kTagReport) {
        std::memcpy(&frame.ranks[std::size_t(from)], received.data(), sizeof(RankReport));
        ++reports;
      }
      // A rank's report is its last message: once all are in, nothing more can come.
      if (reports < size - 1) listen();
      backoff.reset();
      continue;
    }
    if (!stopSent) {
      const auto now = Clock::now();
      if (now - lastProgress >= std::chrono::milliseconds(50)) {
        lastProgress = now;
        if (onProgress && !onProgress(progress())) {
          cancelled = true;
          std::lock_guard lock(mutex);
          stopHandingOut = true;
          renderer.cancel();
        }
      }
      if (cancelled || progress().finished) {
        const std::int32_t flag = cancelled ? 1 : 0;
        for (int r = 1; r < size; ++r) MPI_Send(&flag, 1, MPI_INT32_T, r, kTagStop, MPI_COMM_WORLD);
        stopSent = true;
        continue;
      }
    }
    std::this_thread::sleep_for(backoff.next());
  }
  local.join();
  frame.ranks[0] = local.report();
  group.host().copy(frame.ranks[0].host, sizeof frame.ranks[0].host - 1);
  frame.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  frame.progress = progress();
  frame.image = assembler.film().resolve();
  return frame;
}

void renderAsWorker(RankGroup& group, Renderer& renderer, const World& world, const Camera& camera) {
  int mine = rankThreads(renderer.settings().threads);
  MPI_Gather(&mine, 1, MPI_INT, nullptr, 0, MPI_INT, 0, MPI_COMM_WORLD);

  const WorkPlan plan(renderer.settings());
  std::mutex mutex;
  std::condition_variable unitsCv, outboxCv;
  std::deque<int> units;
  bool stopping = false;
  std::deque<std::vector<std::byte>> outbox;
  auto take = [&]() -> std::optional<int> {
    std::unique_lock lock(mutex);
    unitsCv.wait(lock, [&] { return stopping || !units.empty(); });
    if (units.empty()) return std::nullopt;
    const int unit = units.front();
    units.pop_front();
    return unit;
  };
  auto deliver = [&](int unit, const Renderer::TileSums& sums, std::uint64_t rays) {
    std::vector<std::byte> bytes = packTile(unit, sums, rays);
    std::lock_guard lock(mutex);
    outbox.push_back(std::move(bytes));
    outboxCv.notify_one();
  };
  TileWorkers workers(renderer, world, camera, plan, mine, take, deliver);

  std::int32_t control = 0;
  MPI_Request controlRequest;
  MPI_Irecv(&control, 1, MPI_INT32_T, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &controlRequest);
  std::list<std::pair<MPI_Request, std::vector<std::byte>>> sending;
  auto forgetSent = [&] {
    for (auto it = sending.begin(); it != sending.end();) {
      int done = 0;
      MPI_Test(&it->first, &done, MPI_STATUS_IGNORE);
      it = done ? sending.erase(it) : std::next(it);
    }
  };
  auto sendReady = [&] {
    std::deque<std::vector<std::byte>> ready;
    {
      std::lock_guard lock(mutex);
      ready.swap(outbox);
    }
    for (auto& bytes : ready) {
      auto& [request, buffer] = sending.emplace_back(MPI_REQUEST_NULL, std::move(bytes));
      MPI_Isend(buffer.data(), int(buffer.size()), MPI_BYTE, 0, kTagTile, MPI_COMM_WORLD, &request);
    }
    forgetSent();
    return !ready.empty();
  };
  Backoff backoff;
  bool stopped = false;
  while (!stopped) {
    int arrived = 0;
    MPI_Status status;
    MPI_Test(&controlRequest, &arrived, &status);
    if (arrived) {
      std::lock_guard lock(mutex);
      if (status.MPI_TAG == kTagWork) {
        units.push_back(control);
        unitsCv.notify_one();
        MPI_Irecv(&control, 1, MPI_INT32_T, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &controlRequest);
      } else {
        stopped = true;
        stopping = true;
        if (control) {
          units.clear();
          renderer.cancel();
        }
        unitsCv.notify_all();
      }
    }
    const bool sent = sendReady();
    if (arrived || sent) {
      backoff.reset();
      continue;
    }
    // A large message needs both sides to call MPI before it completes: poll often meanwhile.
    if (!sending.empty()) backoff.reset();
    std::unique_lock lock(mutex);
    outboxCv.wait_for(lock, backoff.next(), [&] { return !outbox.empty(); });
  }
  workers.join();
  // Rank 0 stops a finished frame only once every unit it handed out is in, so what is still
  // in the outbox belongs to a cancelled frame: it is dropped. What is on its way completes.
  while (!sending.empty()) {
    forgetSent();
    std::this_thread::sleep_for(backoff.next());
  }
  RankReport report = workers.report();
  report.rank = group.rank();
  group.host().copy(report.host, sizeof report.host - 1);
  MPI_Send(&report, int(sizeof report), MPI_BYTE, 0, kTagReport, MPI_COMM_WORLD);
}

}  // namespace

DistributedFrame renderFrameAcrossRanks(RankGroup& group, Renderer& renderer, const World& world, const Camera& camera,
                                        const FrameProgressHook& onProgress) {
  try {
    if (group.rank() == 0) return renderAsRoot(group, renderer, world, camera, onProgress);
    renderAsWorker(group, renderer, world, camera);
    return {};
  } catch (const std::exception& e) {
    // The other ranks would wait for this one for ever: end the job.
    fmt::print(stderr, "raygrid: rank {} ({}): {}\n", group.rank(), group.host(), e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
    throw;
  }
}

}  // namespace raygrid
