#include "raygrid/cli/render_options.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include "raygrid/cli/camera_options.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/cli/tone_options.h"

namespace raygrid {

RenderSettings RenderOptions::settings(const SceneDesc& desc) const {
  RenderSettings s;
  if (!resolution.empty()) {
    const Resolution r = parseResolution(resolution);
    s.width = r.width;
    s.height = r.height;
  } else if (desc.imageWidth > 0 && desc.imageHeight > 0) {
    s.width = desc.imageWidth;
    s.height = desc.imageHeight;
  }
  s.spp = spp;
  s.seed = seed;
  s.threads = threads;
  s.maxDepth = maxDepth;
  s.lightRadius = lightRadius;
  s.gloss = gloss;
  s.shadowRaysPerLight = shadowRays;
  s.glossyRaysPerHit = glossyRays;
  s.aov = aov == "depth" ? Aov::Depth : Aov::Color;
  s.textureFilter = textureFilter == "trilinear" ? TextureFilter::Trilinear : TextureFilter::Bilinear;
  return s;
}

GridSettings RenderOptions::gridSettings() const {
  GridSettings g;
  g.resolution = GridResolution::parse(grid);
  g.memoryLimitBytes = std::size_t(gridMemoryMiB * 1024.0 * 1024.0);
  g.lambda = gridLambda;
  g.nestedLambda = gridNested;
  return g;
}

void addGridOptions(CLI::App& cmd, std::string& grid, double& lambda, double& nested) {
  cmd.add_option("--grid", grid, "top-level grid resolution: auto, N, or NXxNYxNZ")->default_val("auto");
  cmd.add_option(
         "--grid-lambda", lambda,
         fmt::format(
             "top-level grid cells per primitive when --grid is auto (default {} for up to {:.0f} primitives, then "
             "{:.0f} cells in all, at least {} per primitive)",
             kMaxAutoLambda, kAutoTopCells / kMaxAutoLambda, kAutoTopCells, kMinAutoLambda))
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--grid-nested", nested, "cells per reference in the nested grids of crowded cells; 0: a flat grid")
      ->default_val(kNestedLambda)
      ->check(CLI::Range(0.0, 64.0));
}

void addDialectOption(CLI::App& cmd, std::string& dialect, int& nffCones) {
  cmd.add_option("--dialect", dialect, ".ray conventions: auto, princeton, jhu or uva")
      ->check(CLI::IsMember({"auto", "princeton", "jhu", "uva"}))
      ->default_val("auto");
  cmd.add_option("--nff-cones", nffCones,
                 "NFF cones and cylinders: facets around each (at least 3), or 0 for exact open cones")
      ->default_val(kDefaultConeSegments)
      ->check(CLI::Range(0, 1 << 16));
}

void addDefaultLightOption(CLI::App& cmd, bool& defaultLight) {
  cmd.add_flag("!--no-default-light", defaultLight,
               "leave a scene without lights unlit (by default it gets a light from over the camera's shoulder)");
}

void addRenderOptions(CLI::App& cmd, RenderOptions& opt) {
  cmd.add_option("scene", opt.scene, "scene file (.ray, .nff, .nff.xz, .obj, .ply, .gltf, .glb, .stl)")->required()->check(CLI::ExistingFile);
  cmd.add_option("--res", opt.resolution, "image size WxH or N (default: the scene's, else 512x512)");
  cmd.add_option("--spp", opt.spp, "jittered samples per pixel, Gaussian-weighted")
      ->default_val(16)
      ->check(CLI::Range(1, 1 << 20));
  cmd.add_option("--seed", opt.seed, "random seed: same seed, scene and options give the same image")->default_val(0);
  cmd.add_option("--threads", opt.threads, "worker threads (0 = every core)")
      ->default_val(0)
      ->check(CLI::Range(0, 1024));
  cmd.add_option("--max-depth", opt.maxDepth, "reflection/refraction depth limit")
      ->default_val(5)
      ->check(CLI::Range(0, 255));
  addGridOptions(cmd, opt.grid, opt.gridLambda, opt.gridNested);
  cmd.add_option("--grid-memory", opt.gridMemoryMiB, "refuse grids estimated above this many MiB")
      ->default_val(4096)
      ->check(CLI::PositiveNumber);
  addDialectOption(cmd, opt.dialect, opt.nffCones);
  cmd.add_option("--light-radius", opt.lightRadius, "radius of every point and spot light (soft shadows)")
      ->check(CLI::NonNegativeNumber);
  addDefaultLightOption(cmd, opt.defaultLight);
  cmd.add_option("--gloss", opt.gloss,
                 "gloss of every reflective material: tangent of the reflection cone's half-angle")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--shadow-rays", opt.shadowRays, "shadow rays per light per sample")
      ->default_val(1)
      ->check(CLI::Range(1, 1024));
  cmd.add_option("--glossy-rays", opt.glossyRays, "glossy reflection rays per sample and hit")
      ->default_val(1)
      ->check(CLI::Range(1, 1024));
  addCameraOptions(cmd, opt.camera);
  addToneOptions(cmd, opt.tone);
  cmd.add_option("--texture-filter", opt.textureFilter,
                 "texture lookups: bilinear (unfiltered, the default) or trilinear (mip-mapped over the pixel's footprint)")
      ->check(CLI::IsMember({"bilinear", "trilinear"}))
      ->default_val("bilinear");
}

}  // namespace raygrid
