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

#include "raygrid/cli/commands.h"
#include "raygrid/cli/progress_reporter.h"
#include "raygrid/cli/render_options.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/cli/stats_report.h"
#include "raygrid/io/image_io.h"
#include "raygrid/render/renderer.h"
#include "raygrid/render/tone_map.h"
#include "raygrid/scene/default_light.h"

namespace raygrid {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onSigint(int) { g_interrupted = true; }

int runRender(const RenderOptions& opt) {
  using Clock = std::chrono::steady_clock;
  checkOutputPath(opt.output);
  const auto t0 = Clock::now();
  SceneDesc desc = loadScene(opt.scene, LoadOptions{parseDialect(opt.dialect), opt.nffCones});
  const auto t1 = Clock::now();
  if (!opt.quiet) {
    for (const auto& w : desc.warnings) fmt::print(stderr, "{}\n", w);
    if (!desc.dialectNote.empty()) fmt::print(stderr, "{}\n", desc.dialectNote);
  }
  const bool lit = opt.defaultLight && addDefaultLight(desc);
  if (!opt.quiet && lit) fmt::print(stderr, "{}\n", defaultLightNote(desc.sourcePath));
  if (!opt.quiet && desc.lights.empty())
    fmt::print(stderr, "{}: warning: the scene has no lights: the image shows only emission, ambient and background\n",
               desc.sourcePath);
  World world = World::build(desc, opt.gridSettings());
  const auto t2 = Clock::now();

  RenderSettings settings = opt.settings(desc);
  checkFilmFits(settings.width, settings.height);
  Renderer renderer(world, settings);
  const Camera camera(applyCameraOverrides(sceneCamera(desc, world), opt.camera, world.bounds()), settings.width,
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

  Image image = renderer.snapshot();
  if (opt.aov == "color" && isEightBitFormat(opt.output)) toneMapImage(image, opt.tone);
  saveImage(image, opt.output, ImageWriteOptions{opt.srgb});
  if (opt.stats) {
    // The render time is the renderer's own (from the first pass to the last), not the polling
    // loop's, whose 50 ms steps would blur short renders.
    StatsTimes times{std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
                     renderer.stats().seconds};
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
  addRenderOptions(*cmd, *opt);
  cmd->add_option("-o,--output", opt->output, "output image; the extension picks the format")->default_val("out.png");
  cmd->add_flag("--srgb", opt->srgb, "encode 8-bit output with the sRGB curve, after --exposure and --tonemap (default: values as written)");
  cmd->add_option("--aov", opt->aov,
                  "what to write: color, or depth (distance along each pixel-centre ray, inf for a miss)")
      ->check(CLI::IsMember({"color", "depth"}))
      ->default_val("color");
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
