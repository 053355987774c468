// The floor under any uniform-grid build on this machine: the cheapest flat grid there is (cells
// from each primitive's bounding box, no overlap tests, one level), timed beside raygrid's own.
//
// usage: build_floor_bench [--repeat N] scene files...
// For each scene and for 1 and 2 threads, the best of N wall-clock times of:
//   refs/prim the flat grid's references per primitive;
//   read    every primitive's bounding box, and the cells it spans, summed (what any build reads);
//   floor   that flat grid: count per cell (atomic), prefix sum, fill (atomic cursors), into
//           fresh memory as a build's arrays are; its order within a cell is not deterministic,
//           so a real build, which must be, costs more than this;
//   raygrid Grid::build at the automatic resolution, which the floor uses too.
// It sets the 50 ns per primitive aimed at against what cannot be avoided: see
// docs/performance.md, "Build time".
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_scan.h>

#include "guarded_main.h"
#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"

namespace raygrid {
namespace {

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct FlatGrid {
  Vec3 lo, inv;
  int n[3];
  // The cells of box b, clamped to the grid.
  void range(const Box& b, int lo3[3], int hi3[3]) const {
    for (int a = 0; a < 3; ++a) {
      auto cell = [&](double x) { return int(std::clamp((x - lo[a]) * inv[a], 0.0, double(n[a] - 1))); };
      lo3[a] = cell(b.lo[a]);
      hi3[a] = cell(b.hi[a]);
    }
  }
  std::size_t cells() const { return std::size_t(n[0]) * n[1] * n[2]; }
  std::size_t linear(int x, int y, int z) const { return (std::size_t(z) * n[1] + y) * n[0] + x; }
};

// The primitives as the floor sees them: triangles, then spheres, each by its bounding box.
struct Prims {
  std::span<const Triangle> triangles;
  std::span<const Sphere> spheres;
  std::size_t size() const { return triangles.size() + spheres.size(); }
  Box box(std::size_t i) const {
    return i < triangles.size() ? triangles[i].bounds() : spheres[i - triangles.size()].bounds();
  }
};

template <class F>
void forEachCell(const FlatGrid& g, const Box& b, F&& f) {
  int lo[3], hi[3];
  g.range(b, lo, hi);
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) f(g.linear(x, y, z));
}

// What every build reads: each triangle's box and its cells. Returns the references.
std::size_t readPass(const FlatGrid& g, const Prims& tris) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, tris.size(), 4096), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t sum) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          int lo[3], hi[3];
          g.range(tris.box(i), lo, hi);
          sum += std::size_t(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
        }
        return sum;
      },
      [](std::size_t a, std::size_t b) { return a + b; });
}

// The flat grid, into fresh memory. Returns the references (to check against readPass).
std::size_t floorBuild(const FlatGrid& g, const Prims& tris) {
  const std::size_t cells = g.cells();
  std::unique_ptr<std::atomic<std::uint32_t>[]> count(new std::atomic<std::uint32_t>[cells + 1]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells + 1, 1 << 16), [&](const auto& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) count[c].store(0, std::memory_order_relaxed);
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tris.size(), 4096), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      forEachCell(g, tris.box(i), [&](std::size_t c) { count[c].fetch_add(1, std::memory_order_relaxed); });
  });
  std::unique_ptr<std::uint32_t[]> offsets(new std::uint32_t[cells + 1]);
  const std::uint32_t total = tbb::parallel_scan(
      tbb::blocked_range<std::size_t>(0, cells + 1, 1 << 16), std::uint32_t(0),
      [&](const tbb::blocked_range<std::size_t>& r, std::uint32_t sum, bool final) {
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          if (final) offsets[c] = sum;
          sum += count[c].load(std::memory_order_relaxed);
        }
        return sum;
      },
      [](std::uint32_t a, std::uint32_t b) { return a + b; });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells + 1, 1 << 16), [&](const auto& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) count[c].store(offsets[c], std::memory_order_relaxed);
  });
  std::unique_ptr<std::uint32_t[]> refs(new std::uint32_t[std::max<std::uint32_t>(total, 1)]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tris.size(), 4096), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      forEachCell(g, tris.box(i),
                  [&](std::size_t c) { refs[count[c].fetch_add(1, std::memory_order_relaxed)] = std::uint32_t(i); });
  });
  return total;
}

template <class F>
double bestOf(int repeat, F&& f) {
  double best = 1e30;
  for (int k = 0; k < repeat; ++k) {
    const double t0 = wallSeconds();
    f();
    best = std::min(best, wallSeconds() - t0);
  }
  return best;
}

int run(int argc, char** argv) {
  int repeat = 5;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else
      files.push_back(a);
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: build_floor_bench [--repeat N] scene files...\n");
    return 2;
  }
  fmt::print("wall clock, best of {}, fresh memory for every build; ns per primitive (triangles and spheres)\n",
             repeat);
  fmt::print("{:<22} {:>10} {:>7} {:>11} {:>10} {:>9} {:>9} {:>9}\n", "scene", "primitives", "threads", "grid",
             "refs/prim", "read", "floor", "raygrid");
  for (const std::string& file : files) {
    const SceneDesc desc = loadScene(file);
    const World world = World::build(desc);
    const Prims tris{world.triangles(), world.spheres()};
    if (tris.size() == 0) {
      fmt::print("{:<22} no triangles or spheres: nothing to bin\n", std::filesystem::path(file).filename().string());
      continue;
    }
    const Grid& grid = world.grid();
    const GridResolution res = grid.resolution();
    const Box box = grid.bounds();
    FlatGrid g{box.lo, {}, {res.nx, res.ny, res.nz}};
    for (int a = 0; a < 3; ++a) g.inv[a] = g.n[a] / box.size()[a];
    const std::size_t refs = readPass(g, tris);
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      std::size_t sink = 0;
      const double read = bestOf(repeat, [&] { sink += readPass(g, tris); });
      const double floor = bestOf(repeat, [&] { sink += floorBuild(g, tris); });
      if (sink != std::size_t(2 * repeat) * refs) {
        std::fprintf(stderr, "build_floor_bench: the floor's references do not match the read pass's\n");
        return 1;
      }
      const double rg = bestOf(repeat, [&] {
        Grid again;
        again.build(tris.triangles, tris.spheres, GridSettings{});
      });
      const double per = 1e9 / double(tris.size());
      fmt::print("{:<22} {:>10} {:>7} {:>11} {:>10.2f} {:>9.1f} {:>9.1f} {:>9.1f}\n",
                 std::filesystem::path(file).filename().string(), tris.size(), threads, res.str(),
                 double(refs) / double(tris.size()), read * per, floor * per, rg * per);
    }
  }
  return 0;
}

}  // namespace
}  // namespace raygrid

int main(int argc, char** argv) { return guardedMain("build_floor_bench", raygrid::run, argc, argv); }
