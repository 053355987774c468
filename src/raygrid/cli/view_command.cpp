// The 'view' subcommand: parses the viewer's options and hands them to runViewer; a build
// without SDL2 says so and exits 1.
#include <charconv>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/cli/camera_options.h"
#include "raygrid/cli/commands.h"
#include "raygrid/cli/tone_options.h"
#include "raygrid/cli/render_options.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/scene/scene_desc.h"

#ifdef RAYGRID_HAVE_VIEWER
#include "raygrid/viewer/viewer.h"
#endif

namespace raygrid {

namespace {

struct ViewArgs {
  std::string scene;
  std::string res = "128x128";
  int scale = 4;
  int refreshMs = 100;
  std::string grid = "auto";
  double gridLambda = 0, gridNested = kNestedLambda;
  int spp = 16;
  std::uint64_t seed = 0;
  int threads = 0;
  std::string script;
  std::string dumpDir;
  std::string dialect = "auto";
  int nffCones = kDefaultConeSegments;
  bool defaultLight = true;
  CameraOverrides camera;
  ToneMapping tone;
  std::string recordPath, playPath;
  std::string textureFilter = "bilinear";
};

int runView(const ViewArgs& a) {
  // Options are checked the same way with or without a viewer, so a typo is reported first.
  int width = 0, height = 0;
  GridSettings grid;
  Dialect dialect = Dialect::Auto;
  try {
    const Resolution res = parseResolution(a.res);
    width = res.width;
    height = res.height;
    checkFilmFits(width, height);
    grid.resolution = GridResolution::parse(a.grid);
    grid.lambda = a.gridLambda;
    grid.nestedLambda = a.gridNested;
    dialect = parseDialect(a.dialect);
  } catch (const std::exception& e) {
    fmt::print(stderr, "raygrid view: {}\n", e.what());
    return 1;
  }
#ifdef RAYGRID_HAVE_VIEWER
  ViewerOptions o;
  o.scenePath = a.scene;
  o.width = width;
  o.height = height;
  o.grid = grid;
  o.dialect = dialect;
  o.nffConeSegments = a.nffCones;
  o.defaultLight = a.defaultLight;
  o.scale = a.scale;
  o.refreshMs = a.refreshMs;
  o.spp = a.spp;
  o.seed = a.seed;
  o.threads = a.threads;
  o.scriptPath = a.script;
  o.dumpDir = a.dumpDir;
  o.camera = a.camera;
  o.tone = a.tone;
  o.recordPath = a.recordPath;
  o.playPath = a.playPath;
  o.textureFilter = a.textureFilter == "trilinear" ? TextureFilter::Trilinear : TextureFilter::Bilinear;
  return runViewer(o);
#else
  (void)width, (void)height, (void)dialect;
  fmt::print(stderr, "raygrid view: this build has no viewer (SDL2 was not found when it was configured)\n");
  return 1;
#endif
}

}  // namespace

void registerViewCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("view", "open an interactive window whose picture refines progressively");
  auto args = std::make_shared<ViewArgs>();
  cmd->add_option("scene", args->scene, "scene file (.ray, .nff, .nff.xz, .obj, .ply, .gltf, .glb, .stl)")->required();
  cmd->add_option("--res", args->res, "film resolution WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--scale", args->scale, "window pixels per film pixel")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--refresh-ms", args->refreshMs, "screen refresh period in ms")
      ->check(CLI::Range(1, 60000))
      ->capture_default_str();
  addGridOptions(*cmd, args->grid, args->gridLambda, args->gridNested);
  cmd->add_option("--spp", args->spp, "samples per pixel")->check(CLI::Range(1, 1 << 16))->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed")->capture_default_str();
  cmd->add_option("--threads", args->threads, "render threads (0: every core)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--script", args->script, "replay timed input events from FILE (see docs/viewer.md)");
  cmd->add_option("--dump-frames", args->dumpDir, "write every displayed frame as PNG into DIR, with index.tsv");
  addDefaultLightOption(*cmd, args->defaultLight);
  addDialectOption(*cmd, args->dialect, args->nffCones);
  addCameraOptions(*cmd, args->camera);
  addToneOptions(*cmd, args->tone);
  cmd->add_option("--record", args->recordPath,
                  "append a '#camera' line to FILE on every C: a camera path for render --camera-path and --play");
  cmd->add_option("--play", args->playPath, "show each camera of a camera path in turn, each once it is complete")
      ->check(CLI::ExistingFile);
  cmd->add_option("--texture-filter", args->textureFilter, "texture lookups: bilinear or trilinear, as for render")
      ->check(CLI::IsMember({"bilinear", "trilinear"}))
      ->capture_default_str();
  cmd->callback([args, &exitCode] { exitCode = runView(*args); });
}

}  // namespace raygrid
