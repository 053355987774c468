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
#include "raygrid/cli/commands.h"
#include "raygrid/cli/depth_preview.h"
#include "raygrid/cli/progress_reporter.h"
#include "raygrid/cli/render_across_ranks.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/cli/stats_report.h"
#include "raygrid/io/image_io.h"
#include "raygrid/render/aov.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/renderer.h"

namespace raygrid {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onSigint(int) { g_interrupted = true; }


int runRender(const RenderOptions& opt) {
  if (const int ranks = launchedRankCount(); ranks > 1) return renderAcrossRanks(opt, ranks);
  checkBeforeLoading(opt);
  LoadedWorld loaded = loadWorld(opt.scene, opt.quiet ? nullptr : stderr);
  const SceneDesc& desc = loaded.desc;
  const World& world = loaded.world;

  const RenderSettings settings = renderSettingsFor(opt, desc);
  Renderer renderer(world, settings);
  const Camera camera(sceneCamera(desc, world.bounds(), double(settings.width) / settings.height), settings.width,
                      settings.height);

  g_interrupted = false;
  auto previous = std::signal(SIGINT, onSigint);
  ProgressReporter progress(
      opt.quiet ? ProgressReporter::Mode::Silent
                : (isatty(fileno(stderr)) ? ProgressReporter::Mode::Bar : ProgressReporter::Mode::Lines));
  renderer.start(camera);
  while (true) {
    const RenderProgress p = renderer.progress();
    progress.update(p);
    if (p.finished) break;
    if (g_interrupted) {
      renderer.stop();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  renderer.wait();
  std::signal(SIGINT, previous);
  const RenderProgress done = renderer.progress();
  progress.finish(done);

  Image image = isSingleRayAov(settings.aov) ? aovOutputImage(renderer, opt.output, opt.aovMax, stderr)
                                             : renderer.snapshot();
  // The colour map's values and the depth mapping are meant to be shown as they are: no second
  // encoding.
  ImageWriteOptions write{opt.srgb && !isCountAov(settings.aov)};
  if (settings.aov == Aov::Depth && isEightBitImagePath(opt.output)) {
    const DepthRange range = mapDepthForDisplay(image);
    write.srgb = false;
    if (!opt.quiet) fmt::print(stderr, "{}\n", depthMappingNote(opt.output, range));
  }
  saveImage(image, opt.output, write);
  if (opt.stats) {
    // The render time is the renderer's own (from the first pass to the last), not the polling
    // loop's, whose 50 ms steps would blur short renders.
    StatsTimes times{loaded.loadSeconds, loaded.buildSeconds, renderer.stats().seconds};
    printStats(stderr, desc, world, renderer, times);
  }
  if (!done.finished) {
    fmt::print(stderr, "raygrid: interrupted: wrote the partial image {} ({} of {} samples)\n", opt.output,
               done.samplesDone, done.samplesTotal);
    return 130;
  }
  if (!opt.quiet) fmt::print(stderr, "wrote {}\n", opt.output);
  return 0;
}

}  // namespace

void registerRenderCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("render", "render a scene file to an image (.png, .ppm, .pfm, .exr)");
  auto opt = std::make_shared<RenderOptions>();
  opt->scene.shading = true;
  addSceneOptions(*cmd, opt->scene);
  addResolutionOption(*cmd, opt->resolution, "default the scene's own, else 512x512");
  addShadingOptions(*cmd, opt->settings);
  cmd->add_option("-o,--output", opt->output, "output image; the extension picks the format")->capture_default_str();
  cmd->add_flag("--srgb", opt->srgb, "encode 8-bit output with the sRGB curve (default: values as written)");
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
