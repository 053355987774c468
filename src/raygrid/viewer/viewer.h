// The interactive viewer behind `raygrid view`: an SDL2 window whose picture refines while the
// renderer works, restarted on every move, resize or setting change.
#pragma once

#include <cstdint>
#include <string>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/tone_map.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct ViewerOptions {
  std::string scenePath;
  Dialect dialect = Dialect::Auto;
  int nffConeSegments = kDefaultConeSegments;  // LoadOptions::nffConeSegments
  bool defaultLight = true;  // light a scene without lights (scene/default_light.h)
  int width = 128, height = 128;  // film resolution; the window is scale times larger
  int scale = 4;                  // window pixels per film pixel (nearest neighbour)
  int refreshMs = 100;            // screen refresh period, whatever the renderer is doing
  GridSettings grid;              // resolution auto by default; its densities serve the G key's rebuilds too
  int spp = 16;
  std::uint64_t seed = 0;
  int threads = 0;                // 0 = every core
  std::string scriptPath;         // timed input events to replay (see input_script.h)
  std::string dumpDir;            // write every displayed frame here (see frame_dump.h)
  CameraOverrides camera;         // the command line's changes to the scene's camera
  ToneMapping tone;               // exposure and tone curve of what the window shows
  std::string recordPath;         // append the camera to this file on every C (a camera path)
  std::string playPath;           // show each camera of this path in turn, each to completion
  TextureFilter textureFilter = TextureFilter::Bilinear;
};

// Runs until the window is closed, Esc is pressed or the script quits. Returns the process
// exit status: 0 on a normal quit, 1 when there is no display or the scene cannot be loaded.
// Never throws; errors are printed on stderr as one line each.
int runViewer(const ViewerOptions& options);

// The key and mouse bindings, one per line, as H prints them.
const char* viewerHelpText();

}  // namespace raygrid
