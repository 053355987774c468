// The grid's build time and memory beside Embree's on the same triangles and spheres and the same
// number of threads: what the build is measured against (docs/performance.md, "Build time").
//
// usage: build_peer_bench [--repeat N] [--threads 1,2] [--grid-lambda L] [--grid-nested L] [--peer none]
//                         [--breakdown] [--digest] [--fresh] scene files...
// For each scene and thread count, the best of N wall-clock times of:
//   raygrid  Grid::build at the automatic resolution (or the given densities), each build a new
//            Grid, its blocks of 128 KiB to 8 MiB those the previous build freed
//            (scene/block_cache.h), as in World's rebuilds; --fresh gives every build fresh
//            memory (the kept blocks freed first);
//   embree   rtcCommitScene alone, on the Embree peer's scene (peer/embree_scene.h: the same
//            triangles as float vertices and an index buffer, round spheres as
//            RTC_GEOMETRY_TYPE_SPHERE_POINT, ellipsoids, cones and planes as user geometry); the
//            device is made once per thread count (threads=N) and the copies are not timed;
//            --peer none leaves it out (to count the build's instructions with perf stat).
// Memory: raygrid's triangle and sphere arrays plus Grid::memoryBytes(); Embree's bytes reported
// through rtcSetDeviceMemoryMonitorFunction after the commit (its geometry buffers and the BVH).
// Planes are tested beside raygrid's grid; Embree's few bytes for their user geometry count. --breakdown adds a line
// per scene of where raygrid's bytes go (the default grid, as World builds it), with the bytes of
// its triangles and spheres were they stored as Embree's buffers store them (float). --digest adds a
// line per scene and thread count with Grid::digest() of the grid built: what a change to the build
// that must leave the grid as it was compares before and after.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <tbb/global_control.h>

#ifdef RAYGRID_HAVE_EMBREE
#include "raygrid/peer/embree_scene.h"
#endif

#include "guarded_main.h"
#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/scene/block_cache.h"

namespace raygrid {
namespace {

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Measure {
  double seconds = 1e30;
  std::size_t bytes = 0;
  std::uint64_t digest = 0;  // of raygrid's grid, when asked for
};

// Where raygrid's bytes go, in MB: the primitives, the top cells' records and distance fields,
// the leaf offsets and references, the blocks.
void printBreakdown(const std::string& name, const World& world) {
  const Grid& grid = world.grid();
  const GridStats s = grid.occupancy();
  const double geometry = double(world.triangles().size() * sizeof(Triangle) + world.spheres().size() * sizeof(Sphere));
  const double top = double(s.cells * (8 + sizeof(GridTopCell)));
  const double leaves = double(s.leafCells + 1) * sizeof(std::uint32_t);
  const double blocks = double(s.leafBlockBytes);
  const double refs = double(grid.memoryBytes()) - top - leaves - blocks;
  const double asFloat =
      double(world.triangles().size() * 9 * sizeof(float) + world.spheres().size() * 4 * sizeof(float));
  fmt::print(
      "{:<22} raygrid MB: triangles and spheres {:.2f} ({:.2f} as float), top cells {:.2f}, leaf offsets "
      "{:.2f}, references {:.2f}, blocks {:.2f}\n",
      name, geometry / 1e6, asFloat / 1e6, top / 1e6, leaves / 1e6, refs / 1e6, blocks / 1e6);
}

Measure raygridBuild(const World& world, const GridSettings& settings, int repeat, bool digest, bool fresh) {
  Measure m;
  for (int k = 0; k < repeat; ++k) {
    if (fresh) blockcache::release();
    Grid grid;
    const double t0 = wallSeconds();
    grid.build(world.triangles(), world.spheres(), settings);
    m.seconds = std::min(m.seconds, wallSeconds() - t0);
    m.bytes =
        grid.memoryBytes() + world.triangles().size() * sizeof(Triangle) + world.spheres().size() * sizeof(Sphere);
    if (digest && k == repeat - 1) m.digest = grid.digest();
  }
  return m;
}

#ifdef RAYGRID_HAVE_EMBREE
// The Embree peer's own scene on a device of `threads` threads: its rebuild() times
// rtcCommitScene alone, and its memory monitor gives the bytes held after the commit.
Measure embreeBuild(const World& world, int threads, int repeat) {
  EmbreeScene scene(world, "", threads);
  Measure best;
  for (int k = 0; k < repeat; ++k) best.seconds = std::min(best.seconds, scene.rebuild());
  best.bytes = scene.memoryBytes();
  return best;
}
#endif

int run(int argc, char** argv) {
  int repeat = 5;
  std::vector<int> threadCounts{1, 2};
  std::vector<std::string> files;
  GridSettings settings;
  bool peer = true, breakdown = false, digest = false, fresh = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--breakdown") {
      breakdown = true;
    } else if (a == "--digest") {
      digest = true;
    } else if (a == "--fresh") {
      fresh = true;
    } else if (a == "--peer" && i + 1 < argc) {
      peer = std::string(argv[++i]) != "none";
    } else if (a == "--grid-lambda" && i + 1 < argc) {
      settings.lambda = std::atof(argv[++i]);
    } else if (a == "--grid-nested" && i + 1 < argc) {
      settings.nestedLambda = std::atof(argv[++i]);
    } else if (a == "--threads" && i + 1 < argc) {
      threadCounts.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');)
        threadCounts.push_back(std::max(1, std::atoi(item.c_str())));
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::fprintf(
        stderr,
        "usage: build_peer_bench [--repeat N] [--threads 1,2] [--grid-lambda L] [--grid-nested L] [--peer none] "
        "[--breakdown] [--digest] [--fresh] scene files...\n");
    return 2;
  }
  fmt::print("wall clock, best of {}; memory = triangles and spheres + grid (raygrid), Embree's monitor (embree)\n",
             repeat);
  fmt::print("{:<22} {:>10} {:>7} {:>11} {:>10} {:>7} {:>10} {:>10} {:>7}\n", "scene", "primitives", "threads",
             "raygrid ms", "embree ms", "ratio", "raygrid MB", "embree MB", "ratio");
  for (const std::string& file : files) {
    const SceneDesc desc = loadScene(file);
    const World world = World::build(desc);
    const std::size_t prims = world.triangles().size() + world.spheres().size();
    const std::string name = std::filesystem::path(file).filename().string();
    if (prims == 0) {
      fmt::print("{:<22} no triangles or spheres\n", name);
      continue;
    }
    for (const int threads : threadCounts) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      const Measure rg = raygridBuild(world, settings, repeat, digest, fresh);
      if (digest) fmt::print("{:<22} {:>10} {:>7} grid digest {:016x}\n", name, prims, threads, rg.digest);
#ifdef RAYGRID_HAVE_EMBREE
      if (!peer) {
        fmt::print("{:<22} {:>10} {:>7} {:>11.2f} {:>10} {:>7} {:>10.2f}\n", name, prims, threads, rg.seconds * 1e3,
                   "-", "-", rg.bytes / 1e6);
        continue;
      }
      const Measure em = embreeBuild(world, threads, repeat);
      fmt::print("{:<22} {:>10} {:>7} {:>11.2f} {:>10.2f} {:>7.2f} {:>10.2f} {:>10.2f} {:>7.2f}\n", name, prims,
                 threads, rg.seconds * 1e3, em.seconds * 1e3, rg.seconds / em.seconds, rg.bytes / 1e6, em.bytes / 1e6,
                 double(rg.bytes) / double(em.bytes));
#else
      fmt::print("{:<22} {:>10} {:>7} {:>11.2f} {:>10} {:>7} {:>10.2f} {:>10} {:>7}\n", name, prims, threads,
                 rg.seconds * 1e3, "-", "-", rg.bytes / 1e6, "-", "-");
#endif
    }
    if (breakdown) printBreakdown(name, world);
  }
  return 0;
}

}  // namespace
}  // namespace raygrid

int main(int argc, char** argv) { return guardedMain("build_peer_bench", raygrid::run, argc, argv); }
