// The 'render' subcommand: scene file to image, with progress, statistics and clean Ctrl-C.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "raygrid/cli/aov_output.h"
#include "raygrid/cli/camera_options.h"
#include "raygrid/cli/commands.h"
#include "raygrid/cli/depth_preview.h"
#include "raygrid/cli/progress_reporter.h"
#include "raygrid/cli/render_across_ranks.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/cli/stats_report.h"
#include "raygrid/cli/tone_options.h"
#include "raygrid/distributed/rank_group.h"
#include "raygrid/io/camera_path.h"
#include "raygrid/io/image_io.h"
#include "raygrid/render/aov.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/renderer.h"
#include "raygrid/render/tone_map.h"

namespace raygrid {

namespace {

// The signal that stopped the render (SIGINT, SIGTERM or SIGHUP), or 0. All three are treated
// alike: the partial image is written, then the exit status is the conventional 128 + signal.
std::atomic<int> g_interrupted{0};
extern "C" void onInterrupt(int signal) { g_interrupted = signal; }
constexpr int kInterruptSignals[] = {SIGINT, SIGTERM, SIGHUP};

int runRender(const RenderOptions& opt) {
  if (const int ranks = launchedRankCount(); ranks > 1) return renderAcrossRanks(opt, ranks);
  checkBeforeLoading(opt);
  LoadedWorld loaded = loadWorld(opt.scene, opt.quiet ? nullptr : stderr);
  const SceneDesc& desc = loaded.desc;
  const World& world = loaded.world;

  const RenderSettings settings = renderSettingsFor(opt, desc);
  Renderer renderer(world, settings);
  const bool sequence = !opt.cameraPath.empty();
  const std::vector<CameraDesc> cameras =
      sequence ? readCameraPath(opt.cameraPath, desc.dialect)
               : std::vector<CameraDesc>{sceneCamera(desc, world.bounds(), double(settings.width) / settings.height)};

  g_interrupted = 0;
  void (*previous[std::size(kInterruptSignals)])(int);
  for (std::size_t i = 0; i < std::size(kInterruptSignals); ++i)
    previous[i] = std::signal(kInterruptSignals[i], onInterrupt);
  ProgressReporter progress(
      opt.quiet ? ProgressReporter::Mode::Silent
                : (isatty(fileno(stderr)) ? ProgressReporter::Mode::Bar : ProgressReporter::Mode::Lines));
  // One bar over every frame: each frame's progress is added to the frames already done.
  auto overall = [&](RenderProgress p, std::size_t frame) {
    const std::uint64_t perFrame = p.samplesTotal;
    p.samplesDone += perFrame * frame;
    p.samplesTotal = perFrame * cameras.size();
    p.passesDone += p.passesTotal * int(frame);
    p.passesTotal *= int(cameras.size());
    p.finished = p.finished && frame + 1 == cameras.size();
    return p;
  };
  RenderProgress done;
  std::string written;
  RenderStats totals;  // over every frame of a camera path
  std::size_t framesRendered = 0;
  for (std::size_t frame = 0; frame < cameras.size(); ++frame) {
    const Camera camera(applyCameraOverrides(cameras[frame], opt.camera, world.bounds()), settings.width,
                        settings.height);
    renderer.start(camera);
    while (true) {
      const RenderProgress p = renderer.progress();
      progress.update(overall(p, frame));
      if (p.finished) break;
      if (g_interrupted != 0) {
        renderer.stop();
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    renderer.wait();
    done = renderer.progress();
    totals += renderer.stats();
    totals.seconds += renderer.stats().seconds;
    ++framesRendered;
    written = sequence ? framePath(opt.output, int(frame)) : opt.output;

    Image image = isSingleRayAov(settings.aov)
                      ? aovOutputImage(renderer, written, opt.aovMax, opt.quiet ? nullptr : stderr)
                      : renderer.snapshot();
    // Exposure and the tone curve are for the colour's 8-bit outputs only: the AOVs' values and
    // views are shown as they are.
    if (settings.aov == Aov::Color && isEightBitImagePath(written)) toneMapImage(image, opt.tone);
    // The colour map's values and the depth mapping are meant to be shown as they are: no second
    // encoding.
    ImageWriteOptions write{opt.srgb && !isCountAov(settings.aov)};
    if (settings.aov == Aov::Depth && isEightBitImagePath(written)) {
      const DepthRange range = mapDepthForDisplay(image);
      write.srgb = false;
      if (!opt.quiet) fmt::print(stderr, "{}\n", depthMappingNote(written, range));
    }
    saveImage(image, written, write);
    if (!done.finished) break;
  }
  for (std::size_t i = 0; i < std::size(kInterruptSignals); ++i) std::signal(kInterruptSignals[i], previous[i]);
  progress.finish(overall(done, cameras.size() - 1));

  if (opt.stats) {
    // The render time is the renderer's own (from the first pass to the last), not the polling
    // loop's, whose 50 ms steps would blur short renders.
    StatsTimes times{loaded.loadSeconds, loaded.buildSeconds, totals.seconds};
    if (sequence) fmt::print(stderr, "stats: rays and time summed over the {} frames rendered\n", framesRendered);
    printStats(stderr, desc, world, totals, renderer.settings(), times);
  }
  if (!done.finished) {
    const int signal = g_interrupted.load();
    const char* name = signal == SIGTERM ? "SIGTERM" : (signal == SIGHUP ? "SIGHUP" : "SIGINT");
    fmt::print(stderr, "raygrid: interrupted by {}: wrote the partial image {} ({} of {} samples)\n", name, written,
               done.samplesDone, done.samplesTotal);
    return 128 + (signal != 0 ? signal : SIGINT);
  }
  if (!opt.quiet)
    fmt::print(stderr, "wrote {}{}\n", written,
               sequence ? fmt::format(" (the last of {} frames)", cameras.size()) : std::string());
  return 0;
}

}  // namespace

void registerRenderCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("render", "render a scene file to an image (.png, .ppm, .pfm, .exr)");
  cmd->footer(RankGroup::builtIn()
                  ? "Across processes or machines: `mpirun -n N raygrid render ...` (or srun) renders one image "
                    "with every rank, the same bytes as one process; rank 0 writes it (docs/distributed.md)."
                  : "This raygrid is built without MPI: `mpirun -n N` with N > 1 is refused (docs/distributed.md).");
  auto opt = std::make_shared<RenderOptions>();
  opt->scene.shading = true;
  addSceneOptions(*cmd, opt->scene);
  addResolutionOption(*cmd, opt->resolution, "default the scene's own, else 512x512");
  addShadingOptions(*cmd, opt->settings);
  addCameraOptions(*cmd, opt->camera);
  addToneOptions(*cmd, opt->tone);
  cmd->add_option("-o,--output", opt->output, "output image; the extension picks the format")->capture_default_str();
  cmd->add_flag("--srgb", opt->srgb,
                "encode 8-bit output with the sRGB curve, after --exposure and --tonemap (default: values as written)");
  cmd->add_option("--aov", opt->aov,
                  "what to write: color; or, from one ray through each pixel's centre, depth (distance to the "
                  "first hit, inf for a miss; in .png and .ppm mapped from white at the nearest hit to grey at the "
                  "farthest), cells (grid cells visited), tests (primitives tested), normal, albedo (diffuse times "
                  "texture) or prim (primitive id as a colour). PNG and PPM show cells and tests through the "
                  "viridis colour map; their min, max and mean go to stderr")
      ->check(CLI::IsMember(std::vector<std::string>(aovNames().begin(), aovNames().end())))
      ->capture_default_str();
  cmd->add_option("--aov-max", opt->aovMax,
                  "the count shown as the colour map's top for --aov cells or tests (default: the image's max), "
                  "so that renders can share a scale")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--camera-path", opt->cameraPath,
                  "render one frame per '#camera' line of FILE (as the viewer's C key prints them) to -o's %04d")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--stats", opt->stats, "print times, rays by kind, grid and memory statistics");
  cmd->add_flag("-q,--quiet", opt->quiet, "no progress or warnings on stderr");
  cmd->callback([opt, &exitCode] {
    try {
      exitCode = runRender(*opt);
    } catch (const std::bad_alloc&) {
      fmt::print(stderr, "raygrid: error: out of memory (try a smaller --res or --grid)\n");
      exitCode = 1;
    } catch (const std::exception& e) {
      fmt::print(stderr, "{}\n", e.what());
      exitCode = 1;
    }
  });
}

}  // namespace raygrid
