// One bench ray set (primary, shadow or secondary) traced ray by ray through World, repeated, so
// that perf and callgrind see one kind of ray alone.
//
// usage: ray_kind_bench SCENE primary|shadow|secondary [--res N] [--repeat K] [--float]
//   --float rounds the geometry to float as `raygrid bench` does when Embree is its peer.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "guarded_main.h"
#include "machine_info.h"
#include "raygrid/cli/bench_rays.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/render/camera.h"

namespace raygrid {

// The timed loop, out of line so that callgrind can count it alone (--toggle-collect='*traceSet*').
[[gnu::noinline]] double traceSet(const World& world, const BenchRaySet& set) {
  double sum = 0;
  if (set.kind == BenchRayKind::Shadow) {
    for (std::size_t i = 0; i < set.size(); ++i) sum += world.occluded(set.rays[i], set.tmax[i]);
  } else {
    for (std::size_t i = 0; i < set.size(); ++i) {
      const auto h = world.intersect(set.rays[i], set.tmax[i]);
      sum += h ? h->t : 0;
    }
  }
  return sum;
}

namespace {

constexpr const char* kUsage = "usage: ray_kind_bench SCENE primary|shadow|secondary [--res N] [--repeat K] [--float]";

// A whole number in [lo, hi] for `option`, or an error naming it.
int positive(const std::string& option, const char* text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < lo || v > hi)
    throw std::invalid_argument(option + " expects a whole number from " + std::to_string(lo) + " to " +
                                std::to_string(hi) + ", not '" + text + "'");
  return int(v);
}

int run(int argc, char** argv) {
  if (argc < 3) throw std::invalid_argument(kUsage);
  SceneOptions opt;
  opt.path = argv[1];
  const std::string kind = argv[2];
  if (kind != "primary" && kind != "shadow" && kind != "secondary")
    throw std::invalid_argument("the ray kind is primary, shadow or secondary, not '" + kind + "'");
  int res = 512, repeat = 3;
  bool toFloat = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--res" || a == "--repeat") && i + 1 < argc) {
      (a == "--res" ? res : repeat) = positive(a, argv[++i], 1, a == "--res" ? 16384 : 1000);
    } else if (a == "--float") {
      toFloat = true;
    } else {
      throw std::invalid_argument("unknown option or missing value '" + a + "'; " + kUsage);
    }
  }
  LoadedWorld loaded = loadWorld(opt, stderr, [&](SceneDesc& d) {
    if (toFloat) {
      roundGeometryToFloat(d);
      putWidestCornerFirst(d);
    }
  });
  const World& world = loaded.world;
  const CameraDesc camera = sceneCamera(loaded.desc, world.bounds(), 1.0);
  const BenchRays rays = makeBenchRays(world, camera, res, res, 1);
  const BenchRaySet& set = kind == "shadow" ? rays.shadow : kind == "secondary" ? rays.secondary : rays.primary;
  if (set.size() == 0) throw std::runtime_error("the scene gives no " + kind + " rays at " + std::to_string(res) + "²");
  double best = 1e300, sum = 0;
  for (int r = 0; r < repeat; ++r) {
    const double t0 = threadCpuSeconds();
    sum += traceSet(world, set);
    best = std::min(best, threadCpuSeconds() - t0);
  }
  std::printf("%s %s %zu rays: %.3f Mrays/s, best of %d, thread CPU time (checksum %.6g)\n", argv[1], kind.c_str(),
              set.size(), double(set.size()) / best * 1e-6, repeat, sum);
  return 0;
}

}  // namespace
}  // namespace raygrid

int main(int argc, char** argv) { return guardedMain("ray_kind_bench", raygrid::run, argc, argv); }
