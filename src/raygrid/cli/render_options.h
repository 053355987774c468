// Options shared by 'render', 'view' and 'bench': resolution, sampling, grid, dialect, NFF cones.
// One definition, so that every subcommand spells and defaults them alike.
#pragma once

#include <cstdint>
#include <string>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/tone_map.h"
#include "raygrid/scene/scene_desc.h"

namespace CLI {
class App;
}

namespace raygrid {

struct RenderOptions {
  std::string scene;
  std::string output = "out.png";
  std::string resolution;  // empty: the scene's own, else 512x512
  std::string grid = "auto";
  double gridMemoryMiB = 4096;        // grids estimated above this are refused
  double gridLambda = 0;              // top-level cells per primitive for an automatic resolution; 0: the default
  double gridNested = kNestedLambda;  // cells per reference in nested grids; 0: a flat grid
  std::string dialect = "auto";
  int nffCones = kDefaultConeSegments;  // facets per NFF cone; 0: exact open cones
  std::string aov = "color";
  int spp = 16;
  std::uint64_t seed = 0;
  int threads = 0;
  int maxDepth = 5;
  double lightRadius = -1;
  double gloss = -1;
  int shadowRays = 1;
  int glossyRays = 1;
  bool defaultLight = true;  // light a scene that has no lights (scene/default_light.h)
  bool srgb = false;
  bool stats = false;
  bool quiet = false;
  CameraOverrides camera;  // --look-from, --look-at, --up, --fov, --aperture, --focus-distance
  ToneMapping tone;        // --exposure, --tonemap
  std::string cameraPath;  // --camera-path: one frame per camera, output names numbered
  std::string textureFilter = "bilinear";

  // The settings for this scene (its own resolution applies when none was given).
  RenderSettings settings(const SceneDesc& desc) const;
  // The grid resolution, densities and memory limit the options ask for.
  GridSettings gridSettings() const;
};

void addRenderOptions(CLI::App& cmd, RenderOptions& opt);
// --grid, --grid-lambda and --grid-nested, for every subcommand that builds a grid.
void addGridOptions(CLI::App& cmd, std::string& grid, double& lambda, double& nested);
// --no-default-light, for the subcommands that shade (render, view).
void addDefaultLightOption(CLI::App& cmd, bool& defaultLight);
// --dialect and --nff-cones, for every subcommand that reads a scene.
void addDialectOption(CLI::App& cmd, std::string& dialect, int& nffCones);

}  // namespace raygrid
