// The options every subcommand shares, each defined once: the scene and how it is read and
// held (render, view, info, bench) and how it is shaded (render, view).
// Defaults come from the structs they fill, so a default is written in one place.
#pragma once

#include <string>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/tone_map.h"
#include "raygrid/scene/scene_desc.h"

namespace CLI {
class App;
}

namespace raygrid {

// The scene file and how it becomes a World.
struct SceneOptions {
  std::string path;
  std::string dialect = "auto";
  int nffCones = kDefaultConeSegments;  // facets per NFF cone; 0: exact open cones
  bool lenient = false;                 // unknown .ray commands are warnings, not errors
  std::string grid = "auto";
  double gridLambda = 0;              // top-level cells per primitive for an automatic resolution; 0: the default
  double gridNested = kNestedLambda;  // cells per reference in nested grids; 0: a flat grid
  double gridMemoryMiB = 4096;        // grids estimated above this are refused
  bool shading = false;               // the subcommand shades (render, view): the default light applies
  bool defaultLight = true;           // light a scene that has no lights (scene/default_light.h)

  // Both throw std::invalid_argument on a value the option parser let through.
  LoadOptions loadOptions() const;
  GridSettings gridSettings() const;
};

// What 'render' takes: the scene, its shading, and where and how the image is written (shared
// by the single-process render and the render across MPI ranks).
struct RenderOptions {
  SceneOptions scene;
  RenderSettings settings;  // width and height from --res or the scene
  std::string resolution;   // empty: the scene's own, else 512x512
  std::string output = "out.png";
  std::string aov = "color";
  double aovMax = 0;  // the count at the top of the cells/tests colour map; 0: the image's max
  bool srgb = false;
  bool stats = false;
  bool quiet = false;
  CameraOverrides camera;  // --look-from, --look-at, --up, --fov, --aperture, --focus-distance
  ToneMapping tone;        // --exposure, --tonemap
  std::string cameraPath;  // --camera-path: one frame per camera, output names numbered
};

// The scene argument, --dialect, --nff-cones, --lenient, the grid options, and for a subcommand
// that shades (opt.shading) --no-default-light.
void addSceneOptions(CLI::App& cmd, SceneOptions& opt);

// --spp, --seed, --threads, --max-depth, --light-radius, --gloss, --shadow-rays, --glossy-rays,
// --light-sampling, --packets, --texture-filter, bound to the settings' own fields and
// defaulting to their initial values.
void addShadingOptions(CLI::App& cmd, RenderSettings& settings);

// --res, bound to text parsed later by parseResolution (scene_setup.h).
void addResolutionOption(CLI::App& cmd, std::string& resolution, const std::string& meaning);

}  // namespace raygrid
