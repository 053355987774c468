// The 'view' subcommand: checks the viewer's options, the display, then loads the scene and
// hands it to runViewer; a build without SDL2 says so and exits 1.
#include <exception>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "raygrid/cli/camera_options.h"
#include "raygrid/cli/commands.h"
#include "raygrid/cli/render_options.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/cli/tone_options.h"

#ifdef RAYGRID_HAVE_VIEWER
#include "raygrid/viewer/viewer.h"
#endif

namespace raygrid {

namespace {

struct ViewArgs {
  SceneOptions scene;
  RenderSettings settings;  // width and height from --res
  std::string res = "128x128";
  int scale = 4;
  int refreshMs = 100;
  std::string script;
  std::string dumpDir;
  CameraOverrides camera;            // --look-from, --look-at, --up, --fov, --aperture, --focus-distance
  ToneMapping tone;                  // --exposure, --tonemap
  std::string recordPath, playPath;  // --record, --play
};

int runView(ViewArgs a) {
  // Options are checked the same way with or without a viewer, and before the display and the
  // scene, so that a typo is reported first and at once.
  try {
    const Resolution res = parseResolution(a.res);
    a.settings.width = res.width;
    a.settings.height = res.height;
    checkFilmFits(res.width, res.height);
    checkSceneOptions(a.scene);
    if (!a.dumpDir.empty()) checkCanCreateFolder(a.dumpDir, "--dump-frames");
    if (!a.recordPath.empty()) checkCanCreate(a.recordPath, "--record");
  } catch (const std::exception& e) {
    fmt::print(stderr, "raygrid view: {}\n", e.what());
    return 1;
  }
#ifdef RAYGRID_HAVE_VIEWER
  try {
    if (!a.script.empty()) checkInputScript(a.script);
  } catch (const std::exception& e) {
    fmt::print(stderr, "raygrid view: {}\n", e.what());
    return 1;
  }
  std::string why;
  const auto display = ViewerDisplay::open(!a.script.empty(), why);
  if (!display) {
    fmt::print(stderr, "raygrid view: {}\n", why);
    return 1;
  }
  ViewerOptions o;
  o.scenePath = a.scene.path;
  o.render = a.settings;
  o.scale = a.scale;
  o.refreshMs = a.refreshMs;
  o.scriptPath = a.script;
  o.dumpDir = a.dumpDir;
  o.camera = a.camera;
  o.tone = a.tone;
  o.recordPath = a.recordPath;
  o.playPath = a.playPath;
  try {
    o.grid = a.scene.gridSettings();
    LoadedWorld loaded = loadWorld(a.scene, stderr);
    return runViewer(*display, o, std::move(loaded.desc), std::move(loaded.world));
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 1;
  }
#else
  fmt::print(stderr, "raygrid view: this build has no viewer (SDL2 was not found when it was configured)\n");
  return 1;
#endif
}

}  // namespace

void registerViewCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("view", kViewSummary);
  auto args = std::make_shared<ViewArgs>();
  args->scene.shading = true;
  addSceneOptions(*cmd, args->scene);
  addResolutionOption(*cmd, args->res, "the film (default 128x128); the window is --scale times larger");
  cmd->add_option("--scale", args->scale, "window pixels per film pixel")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--refresh-ms", args->refreshMs, "screen refresh period in ms")
      ->check(CLI::Range(1, 60000))
      ->capture_default_str();
  addShadingOptions(*cmd, args->settings);
  cmd->add_option("--script", args->script, "replay timed input events from FILE (see docs/viewer.md)");
  cmd->add_option("--dump-frames", args->dumpDir, "write every displayed frame as PNG into DIR, with index.tsv");
  addCameraOptions(*cmd, args->camera);
  addToneOptions(*cmd, args->tone);
  cmd->add_option("--record", args->recordPath,
                  "append a '#camera' line to FILE on every C: a camera path for render --camera-path and --play");
  cmd->add_option("--play", args->playPath, "show each camera of a camera path in turn, each once it is complete")
      ->check(CLI::ExistingFile);
  cmd->callback([args, &exitCode] { exitCode = runView(*args); });
}

}  // namespace raygrid
