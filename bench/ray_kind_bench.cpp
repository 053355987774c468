// One bench ray set (primary, shadow or secondary) traced ray by ray through World, repeated, so
// that perf and callgrind see one kind of ray alone.
//
// usage: ray_kind_bench SCENE primary|shadow|secondary [--res N] [--repeat K] [--float]
#include <cstdio>
#include <cstring>
#include <string>

#include "machine_info.h"
#include "raygrid/cli/bench_rays.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/render/camera.h"

namespace raygrid {
// The timed loop, out of line so that callgrind can count it alone (--toggle-collect=*traceSet*).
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
}  // namespace raygrid

int main(int argc, char** argv) {
  using namespace raygrid;
  if (argc < 3) {
    std::fprintf(stderr, "usage: ray_kind_bench SCENE primary|shadow|secondary [--res N] [--repeat K] [--float]\n");
    return 2;
  }
  SceneOptions opt;
  opt.path = argv[1];
  const std::string kind = argv[2];
  int res = 512, repeat = 3;
  bool toFloat = false;
  for (int i = 3; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--res") && i + 1 < argc)
      res = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--float"))
      toFloat = true;
  }
  LoadedWorld loaded = loadWorld(opt, nullptr, [&](SceneDesc& d) {
    if (toFloat) {
      roundGeometryToFloat(d);
      putWidestCornerFirst(d);
    }
  });
  const World& world = loaded.world;
  const CameraDesc camera = sceneCamera(loaded.desc, world.bounds(), 1.0);
  const BenchRays rays = makeBenchRays(world, camera, res, res, 1);
  const BenchRaySet& set = kind == "shadow" ? rays.shadow : kind == "secondary" ? rays.secondary : rays.primary;
  double best = 1e300, sum = 0;
  for (int r = 0; r < repeat; ++r) {
    const double t0 = threadCpuSeconds();
    sum += raygrid::traceSet(world, set);
    const double s = threadCpuSeconds() - t0;
    best = s < best ? s : best;
  }
  std::printf("%s %s %zu rays: %.3f Mrays/s best of %d (checksum %.6g)\n", argv[1], kind.c_str(), set.size(),
              double(set.size()) / best * 1e-6, repeat, sum);
}
