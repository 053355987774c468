// Benchmark (not a test): one frame of a scene through the renderer, as the viewer and `render`
// run it, timed over repeats (best kept), with the rays traced and a hash of the image bytes, so
// that two settings (threads, shadow walk, packets) can be compared for speed and sameness.
// Usage: realtime_bench [SCENE] [--res N] [--spp N] [--threads N] [--repeats N] [--aov depth]
//                       [--shadows anyhit|nearest] [--packets auto|on|off] [--light-sampling all|one]
//                       [--light-lanes on|off]
//                       [--previews] [--save FILE]
// --previews: instead of whole frames, the time from a restart (a move of the camera) to the
// first coarse picture (RenderProgress::firstPictureMs), as in the viewer, best and median, and
// to the end of the first full-resolution pass behind the coarse ones.
// --save: the last frame's image to FILE (.pfm keeps the film's values to float), to compare two
// builds pixel by pixel (bench/image_diff.py).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "machine_info.h"
#include "raygrid/accel/world.h"
#include "raygrid/io/image_io.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/renderer.h"
#include "raygrid/scene/default_light.h"

using namespace raygrid;

namespace {

// FNV-1a over the image's doubles: equal hashes, equal bytes (for a side-by-side check).
std::uint64_t imageHash(const Image& img) {
  std::uint64_t h = 1469598103934665603ull;
  const auto* p = reinterpret_cast<const unsigned char*>(img.pixels.data());
  for (std::size_t i = 0; i < img.pixels.size() * sizeof(Color); ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";
  RenderSettings s;
  s.packets = Grid::frustumPackets();  // as the command line's --packets auto
  s.spp = 1;
  s.threads = 1;
  int repeats = 3;
  bool previews = false;
  std::string save;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] {
      if (i + 1 >= argc) {
        fmt::print(stderr, "realtime_bench: {} needs a value\n", a);
        std::exit(2);
      }
      return std::string(argv[++i]);
    };
    if (a == "--res")
      s.width = s.height = std::stoi(next());
    else if (a == "--spp")
      s.spp = std::stoi(next());
    else if (a == "--threads")
      s.threads = std::stoi(next());
    else if (a == "--repeats")
      repeats = std::max(1, std::stoi(next()));
    else if (a == "--aov")
      s.aov = next() == "depth" ? Aov::Depth : Aov::Color;
    else if (a == "--shadows")
      s.anyHitShadows = next() != "nearest";
    else if (a == "--light-sampling")
      s.lightSampling = next() == "one" ? LightSampling::One : LightSampling::All;
    else if (a == "--packets") {
      const std::string v = next();
      s.packets = v == "auto" ? Grid::frustumPackets() : v != "off";
    } else if (a == "--light-lanes")
      s.lightLanes = next() != "off";
    else if (a == "--previews")
      previews = true;
    else if (a == "--save")
      save = next();
    else if (a.rfind("--", 0) == 0) {
      fmt::print(stderr, "realtime_bench: unknown option {}\n", a);
      return 2;
    } else
      scene = a;
  }

  SceneDesc desc = loadScene(scene);
  addDefaultLight(desc);
  const World world = World::build(desc);
  const CameraDesc cam = desc.hasCamera ? desc.camera : frameBox(world.bounds());
  fmt::print("machine: {} ({} hardware threads)\n", cpuModel(), std::thread::hardware_concurrency());
  fmt::print("scene: {} ({} triangles, {} spheres, {} planes, {} lights)\n", scene, desc.triangles.size(),
             desc.spheres.size(), desc.planes.size(), desc.lights.size());
  fmt::print(
      "frame: {}x{}, {} spp, aov {}, threads {}, shadows {}, packets {}, lights {}, light lanes {}, {} repeats (best "
      "kept)\n",
      s.width, s.height, s.spp, s.aov == Aov::Depth ? "depth" : "color", s.threads,
      s.anyHitShadows ? "anyhit" : "nearest", s.packets ? "on" : "off",
      s.lightSampling == LightSampling::One ? "one" : "all", s.lightLanes ? "on" : "off", repeats);

  if (previews) {
    s.previewPasses = true;
    Renderer renderer(world, s);
    std::vector<double> ms, full;
    for (int r = 0; r < std::max(repeats, 5); ++r) {
      CameraDesc moved = cam;
      moved.eye = cam.eye + Vec3(0.01 * r, 0, 0);  // a small move, as a drag makes
      const auto t0 = std::chrono::steady_clock::now();
      renderer.restart(Camera(moved, s.width, s.height), s);
      while (renderer.progress().firstPictureMs < 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
      ms.push_back(renderer.progress().firstPictureMs);
      // Then the first whole pass at full resolution (one sample a pixel) behind the coarse ones.
      while (renderer.progress().passesDone < 1 && !renderer.progress().finished)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      full.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    renderer.stop();
    std::sort(ms.begin(), ms.end());
    std::sort(full.begin(), full.end());
    fmt::print("first coarse picture after a restart: best {:.2f} ms, median {:.2f} ms over {} restarts\n", ms.front(),
               ms[ms.size() / 2], ms.size());
    fmt::print("first full-resolution pass after a restart (coarse passes first): best {:.2f} ms, median {:.2f} ms\n",
               full.front(), full[full.size() / 2]);
    return 0;
  }

  Renderer renderer(world, s);
  const Camera camera(cam, s.width, s.height);
  double best = 1e300, bestCpu = 1e300;
  RenderStats stats;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = 1e3 * threadCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    renderer.render(camera);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, ms);
    bestCpu = std::min(bestCpu, 1e3 * threadCpuSeconds() - c0);
    stats = renderer.stats();
  }
  fmt::print("rays: {} ({} eye, {} shadow, {} reflection, {} refraction, {} glossy)\n", stats.totalRays(),
             stats.rays[0], stats.rays[1], stats.rays[2], stats.rays[3], stats.rays[4]);
  fmt::print("best frame: {:.2f} ms ({:.2f} Mrays/s)\n", best, double(stats.totalRays()) / best * 1e-3);
  // With one thread the calling thread renders everything: its CPU time is the render's, free
  // of what other processes on a shared machine take (the bench's own single-thread measure).
  if (s.threads == 1) fmt::print("best frame thread cpu: {:.2f} ms\n", bestCpu);
  const Image image = renderer.snapshot();
  fmt::print("image hash: {:016x}\n", imageHash(image));
  if (!save.empty()) saveImage(image, save);
  return 0;
}
