// runViewer: checks for a display, loads the scene, builds the world and runs the window until
// the user (or the script) quits. Every failure is one line on stderr and a non-zero status.
#include "raygrid/viewer/viewer.h"

#include <cstdio>
#include <cstdlib>
#include <exception>

#include <SDL.h>
#include <fmt/format.h>

#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/scene/default_light.h"
#include "raygrid/viewer/viewer_app.h"

namespace raygrid {

namespace {

bool nonEmptyEnv(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

// SDL_Quit runs however runViewer leaves, so the display connection is always closed.
struct SdlVideo {
  SdlVideo() = default;
  SdlVideo(const SdlVideo&) = delete;
  SdlVideo& operator=(const SdlVideo&) = delete;
  ~SdlVideo() { SDL_Quit(); }
};

}  // namespace

const char* viewerHelpText() {
  return "raygrid view keys:\n"
         "  left drag          orbit around the pivot\n"
         "  right/middle drag  pan\n"
         "  wheel              dolly towards / away from the pivot\n"
         "  W A S D            fly forward, left, back, right\n"
         "  Q E                fly down, up\n"
         "  arrow keys         look left, right, up, down\n"
         "  + -                fly speed up, down\n"
         "  R                  back to the scene's camera\n"
         "  F                  frame the whole scene\n"
         "  G, Shift-G         finer, coarser grid (rebuilt in the background)\n"
         "  ], [               double, halve the samples per pixel\n"
         "  L                  soft shadows on/off\n"
         "  O                  glossy reflections on/off\n"
         "  M                  map: colour, cells visited, primitives tested, normal\n"
         "  P                  pause/resume\n"
         "  C                  print the camera as a #camera line\n"
         "  Shift-S, Ctrl-S    save the film as a PNG in the current folder\n"
         "  I                  status bar over the picture on/off\n"
         "  H                  this help (also in the title bar)\n"
         "  Esc                quit\n";
}

int runViewer(const ViewerOptions& options) {
  // Without any display SDL may pick a driver that blocks or fails obscurely: say it plainly.
  if (!nonEmptyEnv("DISPLAY") && !nonEmptyEnv("WAYLAND_DISPLAY") && !nonEmptyEnv("SDL_VIDEODRIVER")) {
    fmt::print(stderr, "raygrid view: no display (DISPLAY is not set); run it on a desktop or under xvfb-run\n");
    return 1;
  }
  // The window is drawn through its own surface; without this SDL probes OpenGL first to
  // decide whether to back that surface with a texture (a few hundred ms, and useless under Xvfb).
  SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");
  if (SDL_Init(SDL_INIT_VIDEO) != 0) {
    fmt::print(stderr, "raygrid view: no display: {}\n", SDL_GetError());
    SDL_Quit();
    return 1;
  }
  SdlVideo video;

  SceneDesc scene;
  try {
    LoadOptions load;
    load.dialect = options.dialect;
    load.nffConeSegments = options.nffConeSegments;
    scene = loadScene(options.scenePath, load);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 1;
  }
  for (const auto& w : scene.warnings) fmt::print(stderr, "{}\n", w);
  if (options.defaultLight && addDefaultLight(scene)) fmt::print(stderr, "{}\n", defaultLightNote(scene.sourcePath));

  try {
    World world = World::build(scene, options.grid);
    ViewerApp app(options, std::move(scene), std::move(world));
    return app.run();
  } catch (const std::exception& e) {
    fmt::print(stderr, "raygrid view: {}\n", e.what());
    std::fflush(stdout);
    return 1;
  }
}

}  // namespace raygrid
