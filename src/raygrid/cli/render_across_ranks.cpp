#include "raygrid/cli/render_across_ranks.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <new>
#include <optional>
#include <stdexcept>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>

#include "raygrid/cli/progress_reporter.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/cli/stats_report.h"
#include "raygrid/distributed/frame_across_ranks.h"
#include "raygrid/io/image_io.h"
#include "raygrid/scene/default_light.h"

namespace raygrid {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onSigintAcrossRanks(int) { g_interrupted = true; }
// mpirun ends every rank with SIGTERM when one dies or when it is interrupted itself: say that
// the image is not written, and why it may be, beside mpirun's own message.
extern "C" void onSigtermAcrossRanks(int) {
  static const char kMessage[] =
      "raygrid: rank 0: the job is being ended (a rank failed, or the launcher was stopped): no image written\n";
  [[maybe_unused]] const auto written = write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  _exit(143);
}

// Everything a rank needs before the frame; any rank may fail to get it.
struct RankScene {
  std::optional<SceneDesc> desc;
  std::optional<World> world;
  RenderSettings settings;
  double parseSeconds = 0, buildSeconds = 0;
};

// Loads and builds as the single-process render does; only rank 0 (unless quiet) speaks.
void prepare(const RenderOptions& opt, bool root, RankScene& scene) {
  if (root) checkBeforeLoading(opt);
  LoadedWorld loaded = loadWorld(opt.scene, root && !opt.quiet ? stderr : nullptr);
  scene.parseSeconds = loaded.loadSeconds;
  scene.buildSeconds = loaded.buildSeconds;
  scene.settings = renderSettingsFor(opt, loaded.desc);
  scene.desc.emplace(std::move(loaded.desc));
  scene.world.emplace(std::move(loaded.world));
}

void printRankStats(const std::vector<RankReport>& ranks, double seconds) {
  for (const RankReport& r : ranks) {
    const double capacity = seconds * r.threads;
    fmt::print(stderr, "stats: rank {} ({}): {} threads, {} tiles, {} rays, busy {:.3f} s ({:.0f}% of its threads)\n",
               r.rank, r.host, r.threads, r.units, r.stats.totalRays(), r.busySeconds,
               capacity > 0 ? 100 * r.busySeconds / capacity : 0.0);
  }
}

}  // namespace

int renderAcrossRanks(const RenderOptions& opt, int launchedRanks) {
  if (!RankGroup::builtIn()) {
    if (launchedRank() == 0)
      fmt::print(stderr,
                 "raygrid: error: launched as {} MPI ranks, but this raygrid is built without MPI (install "
                 "libopenmpi-dev and rebuild), so it cannot share one image between them\n",
                 launchedRanks);
    else  // mpirun ends the job at the first failure: let rank 0's message out first
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return 1;
  }
  RankGroup group(launchedRanks);
  const bool root = group.rank() == 0;

  // A rank that cannot load the scene (a file missing on its node, say) fails them all; the
  // lowest such rank says why, so a scene error common to all is printed once.
  RankScene scene;
  std::string error;
  try {
    prepare(opt, root, scene);
  } catch (const std::bad_alloc&) {
    error = "raygrid: error: out of memory (try a smaller --res or --grid)";
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (const int failed = group.firstFailure(!error.empty()); failed >= 0) {
    if (failed == group.rank())
      fmt::print(stderr, "{}{}\n", root ? "" : fmt::format("raygrid: rank {} ({}): ", failed, group.host()), error);
    return 1;
  }

  const World& world = *scene.world;
  Renderer renderer(world, scene.settings);
  const Camera camera(sceneCamera(*scene.desc, world.bounds(), double(scene.settings.width) / scene.settings.height),
                      scene.settings.width, scene.settings.height);
  if (!root) {
    // Rank 0 decides when to stop; srun hands a Ctrl-C to every task.
    const auto previous = std::signal(SIGINT, SIG_IGN);
    renderFrameAcrossRanks(group, renderer, world, camera, {});
    std::signal(SIGINT, previous);
    return 0;
  }

  if (!opt.quiet)
    fmt::print(stderr, "rendering across {} ranks; rank 0 is pid {} on {} (SIGINT to it stops and keeps the image)\n",
               group.size(), getpid(), group.host());
  g_interrupted = false;
  const auto previous = std::signal(SIGINT, onSigintAcrossRanks);
  const auto previousTerm = std::signal(SIGTERM, onSigtermAcrossRanks);
  ProgressReporter progress(
      opt.quiet ? ProgressReporter::Mode::Silent
                : (isatty(fileno(stderr)) ? ProgressReporter::Mode::Bar : ProgressReporter::Mode::Lines));
  const DistributedFrame frame = renderFrameAcrossRanks(group, renderer, world, camera, [&](const RenderProgress& p) {
    progress.update(p);
    return !g_interrupted;
  });
  std::signal(SIGINT, previous);
  std::signal(SIGTERM, previousTerm);
  progress.finish(frame.progress);

  saveImage(frame.image, opt.output, ImageWriteOptions{opt.srgb});
  if (opt.stats) {
    RenderStats total;
    for (const RankReport& r : frame.ranks) total += r.stats;
    printStats(stderr, *scene.desc, world, total, scene.settings,
               StatsTimes{scene.parseSeconds, scene.buildSeconds, frame.seconds});
    printRankStats(frame.ranks, frame.seconds);
  }
  if (!frame.progress.finished) {
    fmt::print(stderr, "raygrid: interrupted: wrote the partial image {} ({} of {} samples)\n", opt.output,
               frame.progress.samplesDone, frame.progress.samplesTotal);
    return 130;
  }
  if (!opt.quiet) fmt::print(stderr, "wrote {}\n", opt.output);
  return 0;
}

}  // namespace raygrid
