// The viewer's display check, which runs before the scene is loaded, and runViewer, which runs
// the window until the user (or the script) quits. Every failure is one line and status 1.
#include "raygrid/viewer/viewer.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

#include <SDL.h>
#include <fmt/format.h>

#include "raygrid/viewer/viewer_app.h"

namespace raygrid {

namespace {

bool nonEmptyEnv(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

// Whether SDL_VIDEODRIVER names driver (SDL 2.26 takes one name, not a list).
bool driverRequested(const std::string& driver) {
  const char* requested = std::getenv("SDL_VIDEODRIVER");
  return requested && SDL_strcasecmp(requested, driver.c_str()) == 0;
}

// The display the environment names, for messages.
std::string displayName() {
  if (nonEmptyEnv("DISPLAY")) return fmt::format("DISPLAY={}", std::getenv("DISPLAY"));
  if (nonEmptyEnv("WAYLAND_DISPLAY")) return fmt::format("WAYLAND_DISPLAY={}", std::getenv("WAYLAND_DISPLAY"));
  return fmt::format("SDL_VIDEODRIVER={}", std::getenv("SDL_VIDEODRIVER") ? std::getenv("SDL_VIDEODRIVER") : "");
}

}  // namespace

std::unique_ptr<ViewerDisplay> ViewerDisplay::open(bool scripted, std::string& why) {
  // Without any display SDL may pick a driver that blocks or fails obscurely: say it plainly.
  if (!nonEmptyEnv("DISPLAY") && !nonEmptyEnv("WAYLAND_DISPLAY") && !nonEmptyEnv("SDL_VIDEODRIVER")) {
    why = "no display (DISPLAY is not set); run it on a desktop or under xvfb-run";
    return nullptr;
  }
  // The window is drawn through its own surface; without this SDL probes OpenGL first to
  // decide whether to back that surface with a texture (a few hundred ms, and useless under Xvfb).
  SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");
  // Only the window systems the environment names are tried, one at a time: left to itself SDL
  // would probe Wayland too (which complains on stderr) and then fall back to a driver that shows
  // no window. SDL_VIDEODRIVER, when set, is SDL's to follow.
  std::vector<const char*> systems;
  if (!nonEmptyEnv("SDL_VIDEODRIVER")) {
    if (nonEmptyEnv("DISPLAY")) systems.push_back("x11");
    if (nonEmptyEnv("WAYLAND_DISPLAY")) systems.push_back("wayland");
  }
  if (systems.empty()) systems.push_back(nullptr);
  std::string errors;
  bool up = false;
  for (const char* system : systems) {
    if (system) SDL_SetHint(SDL_HINT_VIDEODRIVER, system);
    if (SDL_Init(SDL_INIT_VIDEO) == 0) {
      up = true;
      break;
    }
    errors += (errors.empty() ? "" : "; ") + std::string(SDL_GetError());
    SDL_Quit();
  }
  if (!up) {
    why = fmt::format("no display (cannot open {}: {}); run it on a desktop or under xvfb-run", displayName(), errors);
    return nullptr;
  }
  std::unique_ptr<ViewerDisplay> display(new ViewerDisplay);  // from here SDL_Quit runs however we leave
  const char* current = SDL_GetCurrentVideoDriver();
  const std::string driver = current ? current : "";
  if (driver != "offscreen" && driver != "dummy") return display;
  if (!driverRequested(driver)) {
    // SDL falls back to these when the display named cannot be reached (no X server there, or
    // SSH without X forwarding): the window would exist nowhere.
    why = fmt::format(
        "no display (cannot open {}; SDL fell back to its '{}' driver, which shows no window); run it on a desktop "
        "or under xvfb-run",
        displayName(), driver);
    return nullptr;
  }
  if (!scripted) {
    why = fmt::format(
        "SDL_VIDEODRIVER={} shows no window, so nothing but a script could end the run: give --script FILE "
        "(docs/viewer.md), or unset SDL_VIDEODRIVER to use the display",
        driver);
    return nullptr;
  }
  return display;
}

ViewerDisplay::~ViewerDisplay() { SDL_Quit(); }

void checkInputScript(const std::string& path) { (void)loadViewerScript(path); }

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

int runViewer(const ViewerDisplay& display, const ViewerOptions& options, SceneDesc scene, World world) {
  (void)display;  // proof that SDL video is up on a display that shows windows
  try {
    ViewerApp app(options, std::move(scene), std::move(world));
    return app.run();
  } catch (const std::exception& e) {
    fmt::print(stderr, "raygrid view: {}\n", e.what());
    std::fflush(stdout);
    return 1;
  }
}

}  // namespace raygrid
