#include "raygrid/cli/render_options.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/io/file_access.h"
#include "raygrid/io/scene_loader.h"

namespace raygrid {

namespace {

// The limits of the shading options, for render and view alike.
constexpr int kMaxThreads = 1024;
constexpr int kMaxDepth = 255;
constexpr int kMaxRaysPerHit = 1024;

}  // namespace

LoadOptions SceneOptions::loadOptions() const {
  LoadOptions o;
  o.dialect = parseDialect(dialect);
  o.nffConeSegments = nffCones;
  o.lenient = lenient;
  return o;
}

GridSettings SceneOptions::gridSettings() const {
  GridSettings g;
  g.resolution = GridResolution::parse(grid);
  g.memoryLimitBytes = std::size_t(gridMemoryMiB * 1024.0 * 1024.0);
  g.lambda = gridLambda;
  g.nestedLambda = gridNested;
  return g;
}

void addSceneOptions(CLI::App& cmd, SceneOptions& opt) {
  cmd.add_option("scene", opt.path, "scene file (" + std::string(kSceneExtensions) + ")")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--dialect", opt.dialect, ".ray conventions: auto, princeton, or jhu (uva is the same as jhu)")
      ->check(CLI::IsMember({"auto", "princeton", "jhu", "uva"}))
      ->capture_default_str();
  cmd.add_flag("--lenient", opt.lenient,
               ".ray: skip unknown commands with a warning (files of other course variants) instead of failing");
  // Process-wide, as every reader opens its files through io/file_access.h.
  cmd.add_option_function<std::string>(
      "--restrict-paths",
      [](const std::string& list) {
        try {
          setReadableFolders(splitFolderList(list));
        } catch (const std::runtime_error& e) {
          throw CLI::ValidationError("--restrict-paths", e.what());
        }
      },
      "read only files that resolve, after symlinks, inside these folders (DIR[,DIR...]); for untrusted scenes");
  cmd.add_option("--nff-cones", opt.nffCones,
                 "NFF cones and cylinders: facets around each (at least 3), or 0 for exact open cones")
      ->capture_default_str()
      ->check(CLI::Range(0, 1 << 16));
  cmd.add_option("--grid", opt.grid, "top-level grid resolution: auto, N, or NXxNYxNZ")->capture_default_str();
  cmd.add_option(
         "--grid-lambda", opt.gridLambda,
         fmt::format(
             "top-level grid cells per primitive when --grid is auto (default {} for up to {:.0f} primitives, then "
             "{:.0f} cells in all, at least {} per primitive)",
             kMaxAutoLambda, kAutoTopCells / kMaxAutoLambda, kAutoTopCells, kMinAutoLambda))
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--grid-nested", opt.gridNested,
                 "cells per reference in the nested grids of crowded cells; 0: a flat grid")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 64.0));
  cmd.add_option("--grid-memory", opt.gridMemoryMiB, "refuse grids estimated above this many MiB")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  if (opt.shading)
    cmd.add_flag("!--no-default-light", opt.defaultLight,
                 "leave a scene without lights unlit (by default it gets a light from over the camera's shoulder)");
}

void addShadingOptions(CLI::App& cmd, RenderSettings& s) {
  cmd.add_option("--spp", s.spp, "jittered samples per pixel, Gaussian-weighted")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxSpp));
  cmd.add_option("--seed", s.seed, "random seed: same seed, scene and options give the same image")
      ->capture_default_str();
  cmd.add_option("--threads", s.threads, "worker threads (0 = every core)")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxThreads));
  cmd.add_option("--max-depth", s.maxDepth, "reflection/refraction depth limit")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxDepth));
  cmd.add_option("--light-radius", s.lightRadius,
                 "radius of every point and spot light (soft shadows); default: each light's own")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--gloss", s.gloss,
                 "gloss of every reflective material: tangent of the reflection cone's half-angle; default: each "
                 "material's own")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--shadow-rays", s.shadowRaysPerLight, "shadow rays per light per sample")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxRaysPerHit));
  cmd.add_option("--glossy-rays", s.glossyRaysPerHit, "glossy reflection rays per sample and hit")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxRaysPerHit));
  cmd.add_option_function<std::string>(
         "--light-sampling",
         [&s](const std::string& v) { s.lightSampling = v == "one" ? LightSampling::One : LightSampling::All; },
         "all: shadow rays to every light at every hit; one: to one light a hit, picked by what it gives there "
         "unshadowed (fewer rays, noisier samples, the same image on average)")
      ->check(CLI::IsMember({"all", "one"}))
      ->default_str("all");
  // auto: where packets pay, that is where the frustum kernel runs.
  s.packets = Grid::frustumPackets();
  cmd.add_option_function<std::string>(
         "--packets", [&s](const std::string& v) { s.packets = v == "auto" ? Grid::frustumPackets() : v == "on"; },
         fmt::format("on: the rays of 4x4 pixels traced 16 at a time, level by level of their ray trees; off: one "
                     "at a time (the same image); auto: on where the frustum kernel runs (AVX-512), here {}",
                     Grid::frustumPackets() ? "on" : "off"))
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->default_str("auto");
  cmd.add_option_function<std::string>(
         "--texture-filter",
         [&s](const std::string& name) {
           s.textureFilter = name == "trilinear" ? TextureFilter::Trilinear : TextureFilter::Bilinear;
         },
         "texture lookups: bilinear (unfiltered, the default) or trilinear (mip-mapped over the pixel's footprint)")
      ->check(CLI::IsMember({"bilinear", "trilinear"}));
}

void addResolutionOption(CLI::App& cmd, std::string& resolution, const std::string& meaning) {
  cmd.add_option("--res", resolution, "image size WxH or N (N by N): " + meaning);
}

}  // namespace raygrid
