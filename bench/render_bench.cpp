// Benchmark (not a test): time and Mrays/s of a scene at a resolution and spp, at several thread
// counts, interleaved and repeated, with the machine, scene and ray counts it measured.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "machine_info.h"
#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/renderer.h"

using namespace raygrid;

int main(int argc, char** argv) {
  const std::string scene = argc > 1 ? argv[1] : std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";
  const int size = argc > 2 ? std::atoi(argv[2]) : 512;
  const int spp = argc > 3 ? std::atoi(argv[3]) : 16;
  const int repeats = argc > 4 ? std::atoi(argv[4]) : 2;
  const std::vector<int> threadCounts{1, 2};

  const SceneDesc desc = loadScene(scene);
  const World world = World::build(desc);
  fmt::print("machine: {} ({} hardware threads)\n", cpuModel(), std::thread::hardware_concurrency());
  fmt::print("scene: {} ({} triangles, {} spheres, {} planes, {} lights), grid {}\n", scene, desc.triangles.size(),
             desc.spheres.size(), desc.planes.size(), desc.lights.size(), world.grid().resolution().str());
  fmt::print("image: {}x{}, {} spp, max depth 5; runs interleaved by thread count, {} repeats, best time kept\n", size,
             size, spp, repeats);

  std::vector<double> best(threadCounts.size(), 1e300);
  std::vector<std::uint64_t> rays(threadCounts.size());
  for (int r = 0; r < repeats; ++r)
    for (std::size_t i = 0; i < threadCounts.size(); ++i) {
      RenderSettings s;
      s.width = s.height = size;
      s.spp = spp;
      s.threads = threadCounts[i];
      Renderer renderer(world, s);
      const Camera cam(desc.hasCamera ? desc.camera : frameBox(world.bounds()), size, size);
      const auto t0 = std::chrono::steady_clock::now();
      renderer.render(cam);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const RenderStats st = renderer.stats();
      fmt::print(
          "run {} threads {}: {:.3f} s, {} rays ({} eye, {} shadow, {} reflection, {} refraction, {} glossy), {:.3f} "
          "Mrays/s\n",
          r + 1, threadCounts[i], secs, st.totalRays(), st.rays[0], st.rays[1], st.rays[2], st.rays[3], st.rays[4],
          double(st.totalRays()) / secs * 1e-6);
      best[i] = std::min(best[i], secs);
      rays[i] = st.totalRays();
    }
  for (std::size_t i = 0; i < threadCounts.size(); ++i)
    fmt::print("best threads {}: {:.3f} s, {:.3f} Mrays/s\n", threadCounts[i], best[i],
               double(rays[i]) / best[i] * 1e-6);
  fmt::print("speedup 2 threads over 1: {:.2f}x\n", best[0] / best[1]);
  return 0;
}
