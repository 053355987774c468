// The interactive viewer behind `raygrid view`: an SDL2 window whose picture refines while the
// renderer works, restarted on every move, resize or setting change.
#pragma once

#include <memory>
#include <string>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/world.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/tone_map.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct ViewerOptions {
  std::string scenePath;   // names the saved films
  RenderSettings render;   // the film's size and every shading option; the window is scale times larger
  int scale = 4;           // window pixels per film pixel (nearest neighbour)
  int refreshMs = 100;     // screen refresh period, whatever the renderer is doing
  GridSettings grid;       // the densities and memory limit the G key's rebuilds keep
  std::string scriptPath;  // timed input events to replay (see input_script.h)
  std::string dumpDir;     // write every displayed frame here (see frame_dump.h)
  CameraOverrides camera;  // the command line's changes to the scene's camera
  ToneMapping tone;        // exposure and tone curve of what the window shows
  std::string recordPath;  // append the camera to this file on every C (a camera path)
  std::string playPath;    // show each camera of this path in turn, each to completion
};

// The SDL video subsystem on a display that shows windows. open() refuses SDL's headless
// drivers (offscreen, dummy), which it falls back to when the display cannot be reached and in
// which the viewer would run invisibly for ever, unless SDL_VIDEODRIVER names one on purpose;
// such a driver needs a script to end the run (scripted is false: refused as well).
class ViewerDisplay {
 public:
  // Null with the reason in `why` (one line, without the "raygrid view: " prefix) on failure.
  static std::unique_ptr<ViewerDisplay> open(bool scripted, std::string& why);
  ~ViewerDisplay();
  ViewerDisplay(const ViewerDisplay&) = delete;
  ViewerDisplay& operator=(const ViewerDisplay&) = delete;

 private:
  ViewerDisplay() = default;
};

// Refuses (std::runtime_error naming the file and line) a script the viewer could not replay,
// so that it is found before the scene is loaded.
void checkInputScript(const std::string& path);

// Runs until the window is closed, Esc is pressed or the script quits, on an open display.
// Returns the process exit status: 0 on a normal quit, 1 when the window cannot be had.
// Never throws; errors are printed on stderr as one line each.
int runViewer(const ViewerDisplay& display, const ViewerOptions& options, SceneDesc scene, World world);

// The key and mouse bindings, one per line, as H prints them.
const char* viewerHelpText();

}  // namespace raygrid
