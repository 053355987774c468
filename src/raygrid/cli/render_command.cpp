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
#include "raygrid/io/camera_path.h"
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
  // A camera path renders one numbered image per camera; its output names are checked first.
  const bool sequence = !opt.cameraPath.empty();
  checkOutputPath(sequence ? framePath(opt.output, 0) : opt.output);
  const auto t0 = Clock::now();
  SceneDesc desc = loadScene(opt.scene, LoadOptions{parseDialect(opt.dialect), opt.nffCones});
  const auto t1 = Clock::now();
  if (!opt.quiet) {
    for (const auto& w : desc.warnings) fmt::print(stderr, "{}\n", w);
    if (!desc.dialectNote.empty()) fmt::print(stderr, "{}\n", desc.dialectNote);
  }
  const std::vector<CameraDesc> path = sequence ? readCameraPath(opt.cameraPath, desc.dialect) : std::vector<CameraDesc>{};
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
  const std::vector<CameraDesc> cameras = sequence ? path : std::vector<CameraDesc>{sceneCamera(desc, world)};

  g_interrupted = false;
  auto previous = std::signal(SIGINT, onSigint);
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
  double renderSeconds = 0;
  for (std::size_t frame = 0; frame < cameras.size(); ++frame) {
    const Camera camera(applyCameraOverrides(cameras[frame], opt.camera, world.bounds()), settings.width,
                        settings.height);
    renderer.start(camera);
    while (true) {
      const RenderProgress p = renderer.progress();
      progress.update(overall(p, frame));
      if (p.finished) break;
      if (g_interrupted) {
        renderer.stop();
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    renderer.wait();
    done = renderer.progress();
    renderSeconds += renderer.stats().seconds;
    Image image = renderer.snapshot();
    if (opt.aov == "color" && isEightBitFormat(opt.output)) toneMapImage(image, opt.tone);
    written = sequence ? framePath(opt.output, int(frame)) : opt.output;
    saveImage(image, written, ImageWriteOptions{opt.srgb});
    if (!done.finished) break;
  }
  std::signal(SIGINT, previous);
  const bool finished = done.finished;
  progress.finish(overall(done, cameras.size() - 1));

  if (opt.stats) {
    // The render time is the renderer's own (from the first pass to the last), not the polling
    // loop's, whose 50 ms steps would blur short renders.
    StatsTimes times{std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
                     renderSeconds};
    printStats(stderr, desc, world, renderer, times);
  }
  if (!finished) {
    fmt::print(stderr, "raygrid: interrupted: wrote the partial image {} ({} of {} samples)\n", written,
               done.samplesDone, done.samplesTotal);
    return 130;
  }
  if (!opt.quiet)
    fmt::print(stderr, "wrote {}{}\n", written,
               sequence ? fmt::format(" (the last of {} frames)", cameras.size()) : std::string());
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
