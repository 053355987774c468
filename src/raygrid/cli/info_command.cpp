// The 'info' subcommand: what a scene contains and how the grid holds it, without rendering.
#include <exception>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "raygrid/cli/commands.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/geometry/triangle_quad.h"
#include "raygrid/render/camera.h"
#include "raygrid/scene/default_light.h"

namespace raygrid {

namespace {

std::string vec(const Vec3& v) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", v.x, v.y, v.z); }

int runInfo(const SceneOptions& opt) {
  checkSceneOptions(opt);
  // Warnings and the dialect are part of what info reports: on stdout, ahead of the rest.
  const LoadedWorld loaded = loadWorld(opt, stdout);
  const SceneDesc& desc = loaded.desc;
  const World& world = loaded.world;
  fmt::print("scene: {}\n", desc.sourcePath);
  std::size_t ellipsoids = 0;
  for (const auto& s : desc.spheres) ellipsoids += s.ellipsoid;
  fmt::print(
      "counts: {} triangles, {} spheres ({} ellipsoids), {} cones, {} planes, {} lights, {} materials, {} textures\n",
      desc.triangles.size(), desc.spheres.size(), ellipsoids, desc.cones.size(), desc.planes.size(), desc.lights.size(),
      desc.materials.size(), desc.textures.size());
  const Box b = world.bounds();
  if (b.empty())
    fmt::print("bounds: empty (no triangles or spheres)\n");
  else
    fmt::print("bounds: {} to {} (size {})\n", vec(b.lo), vec(b.hi), vec(b.size()));
  const CameraDesc cam = sceneCamera(desc, world.bounds());
  fmt::print("camera: {} eye {} dir {} up {} vertical half-angle {:.6g} rad\n", desc.hasCamera ? "scene" : "framed",
             vec(cam.eye), vec(cam.dir), vec(cam.up), cam.halfAngle);
  if (desc.lights.empty())
    fmt::print("lights: none; render and view add a directional light travelling {} (--no-default-light: unlit)\n",
               vec(defaultLight(desc).direction));
  const Grid& g = world.grid();
  const GridStats o = g.occupancy();
  // Per primitive in the grid (outliers excluded): what --grid-lambda sets, and autoLambda chose.
  const std::size_t inGrid = world.triangles().size() + world.spheres().size() - o.outliers;
  fmt::print("grid: {} = {} cells ({:.2f} per primitive) over {} to {}, built in {:.3f} s, {:.2f} MiB\n",
             g.resolution().str(), g.cellCount(), inGrid ? double(g.cellCount()) / double(inGrid) : 0.0,
             vec(g.bounds().lo), vec(g.bounds().hi), g.buildSeconds(), double(g.memoryBytes()) / (1024.0 * 1024.0));
  if (world.opaqueGridBytes() > 0) {
    // Shadow rays' first walk in a scene with transmissive triangles or spheres.
    const Grid& og = world.opaqueGrid();
    fmt::print(
        "shadow grid: {} over the opaque triangles and spheres, built in {:.3f} s, {:.2f} MiB with "
        "their copies\n",
        og.resolution().str(), og.buildSeconds(), double(world.opaqueGridBytes()) / (1024.0 * 1024.0));
  }
  fmt::print(
      "occupancy: {} non-empty cells ({:.1f} %), {} references, {:.2f} per cell, {:.2f} per non-empty cell, max {}, "
      "{} primitives in more than one cell, {} huge primitives kept out of the cells (tested on every ray)\n",
      o.nonEmptyCells, o.cells ? 100.0 * double(o.nonEmptyCells) / double(o.cells) : 0.0, o.totalRefs,
      o.meanRefsPerCell, o.meanRefsPerNonEmptyCell, o.maxRefsPerCell, o.multiCellPrims, o.outliers);
  fmt::print(
      "nested: {} crowded cells split into nested grids; {} leaf cells, {} references, {:.2f} per leaf, at "
      "most {}\n",
      o.nestedGrids, o.leafCells, o.leafRefs, o.leafCells ? double(o.leafRefs) / double(o.leafCells) : 0.0,
      o.maxRefsPerLeaf);
  fmt::print("blocks: {} blocks of four triangles (AVX) in the leaves of at least {} triangles, {:.2f} MiB{}\n",
             o.leafBlocks, o.leafBlocks ? o.minTrianglesPerBlockedLeaf : 0,
             double(o.leafBlockBytes) / (1024.0 * 1024.0),
             quadTestAvailable() ? "" : " (none: no AVX, or RAYGRID_SIMD=sse2)");
  return 0;
}

}  // namespace

void registerInfoCommand(CLI::App& app, int& exitCode) {
  auto* cmd =
      app.add_subcommand("info", "print a scene's dialect, counts, bounds, camera, grid resolution and occupancy");
  auto opt = std::make_shared<SceneOptions>();
  addSceneOptions(*cmd, *opt);
  cmd->callback([opt, &exitCode] {
    try {
      exitCode = runInfo(*opt);
    } catch (const std::exception& e) {
      fmt::print(stderr, "{}\n", e.what());
      exitCode = 1;
    }
  });
}

}  // namespace raygrid
