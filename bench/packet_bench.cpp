// Packet bench: the renderer's camera rays in 4×2 and 4×4 pixel blocks and their shadow rays toward
// the first light, timed through raygrid's single-ray and packet queries (and Embree's 8- and
// 16-ray calls where it is built in), one thread; every packet answer is checked against the
// single-ray one (a mismatch exits 1).
//
// usage: packet_bench [--res N] [--repeat R] [--only primary8|shadow8|primary16|shadow16] scene files...
//   prints one line per scene and measure: Mrays/s, best of R runs (thread CPU time). --only
//   times that one packet measure alone, R runs, for a profiler (the answers are still checked).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "machine_info.h"
#include "raygrid/accel/world.h"
#include "raygrid/geometry/ray_offset.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"
#include "raygrid/scene/framing_view.h"
#ifdef RAYGRID_HAVE_EMBREE
#include "raygrid/peer/embree_scene.h"
#endif

namespace raygrid {
namespace {

// Rays in packet order: packet p is rays [p·width, (p + 1)·width), lanes of `valid` set.
struct PacketRays {
  int width = 8;
  std::vector<Ray> rays;
  std::vector<double> tmax;
  std::vector<unsigned> valid;
  std::size_t count = 0;  // valid rays
};

// One answer per ray, comparable bit for bit: t (∞ for a miss, 1 for occluded) and the primitive.
struct Answer {
  double t = kInfinity;
  std::uint32_t kind = 0, index = 0;
  bool operator==(const Answer& o) const {
    return std::bit_cast<std::uint64_t>(t) == std::bit_cast<std::uint64_t>(o.t) && kind == o.kind && index == o.index;
  }
};

double bestOf(int repeat, const std::function<void()>& run) {
  double best = kInfinity;
  for (int i = 0; i < repeat; ++i) {
    const double t0 = threadCpuSeconds();
    run();
    best = std::min(best, threadCpuSeconds() - t0);
  }
  return best;
}

// Camera rays for every bw×bh block of a res×res image, lanes row by row within the block.
PacketRays primaryBlocks(const Camera& cam, int res, int bw, int bh) {
  PacketRays p;
  p.width = bw * bh;
  for (int by = 0; by < res; by += bh)
    for (int bx = 0; bx < res; bx += bw) {
      unsigned valid = 0;
      for (int k = 0; k < p.width; ++k) {
        const int x = bx + k % bw, y = by + k / bw;
        const bool in = x < res && y < res;
        p.rays.push_back(cam.pixelCentreRay(std::min(x, res - 1), std::min(y, res - 1)));
        p.tmax.push_back(kInfinity);
        valid |= unsigned(in) << k;
      }
      p.valid.push_back(valid);
      p.count += std::size_t(std::popcount(valid));
    }
  return p;
}

// Shadow rays from the primary packets' single-ray hits toward `light`: a lane whose primary ray
// missed is not valid.
PacketRays shadowBlocks(const World& world, const PacketRays& primary, const Vec3& light) {
  PacketRays s;
  s.width = primary.width;
  for (std::size_t p = 0; p < primary.valid.size(); ++p) {
    unsigned valid = 0;
    for (int k = 0; k < primary.width; ++k) {
      const std::size_t i = p * std::size_t(primary.width) + std::size_t(k);
      const Ray& eye = primary.rays[i];
      const auto h = (primary.valid[p] >> k & 1) ? world.intersect(eye, kInfinity) : std::nullopt;
      if (!h) {
        s.rays.push_back(eye);
        s.tmax.push_back(1);
        continue;
      }
      const SurfacePoint sp = world.surface(eye, *h, World::SurfaceUv::WhenTextured);
      const Vec3 n = dot(sp.ng, eye.dir) > 0 ? -sp.ng : sp.ng;
      const Vec3 o = offsetRayOrigin(sp.p, n, light - sp.p, sp.offsetScale);
      s.rays.push_back(Ray{o, light - o});
      s.tmax.push_back(1);
      valid |= 1u << k;
    }
    s.valid.push_back(valid);
    s.count += std::size_t(std::popcount(valid));
  }
  return s;
}

std::vector<Answer> singleAnswers(const World& world, const PacketRays& p, bool shadow) {
  std::vector<Answer> out(p.rays.size());
  for (std::size_t i = 0; i < p.rays.size(); ++i) {
    if (!(p.valid[i / std::size_t(p.width)] >> (i % std::size_t(p.width)) & 1)) continue;
    if (shadow) {
      out[i].t = world.occluded(p.rays[i], p.tmax[i]) ? 1 : kInfinity;
    } else if (const auto h = world.intersect(p.rays[i], p.tmax[i])) {
      out[i] = {h->t, std::uint32_t(h->prim.kind), h->prim.index};
    }
  }
  return out;
}

// The packet queries over every packet of p, answers into out (when given).
void packetPass(const World& world, const PacketRays& p, bool shadow, std::vector<Answer>* out,
                TraversalStats* stats = nullptr) {
  Hit hits[16];
  const std::size_t w = std::size_t(p.width);
  for (std::size_t q = 0; q < p.valid.size(); ++q) {
    const Ray* rays = &p.rays[q * w];
    const double* tmax = &p.tmax[q * w];
    unsigned found;
    if (w == 8)
      found = shadow ? world.occluded8(rays, tmax, p.valid[q], stats)
                     : world.intersect8(rays, tmax, p.valid[q], hits, stats);
    else
      found = shadow ? world.occluded16(rays, tmax, p.valid[q], stats)
                     : world.intersect16(rays, tmax, p.valid[q], hits, stats);
    if (!out) continue;
    for (unsigned m = p.valid[q]; m; m &= m - 1) {
      const int k = std::countr_zero(m);
      Answer& a = (*out)[q * w + std::size_t(k)];
      a = {};
      if (found >> k & 1)
        a = shadow ? Answer{1, 0, 0} : Answer{hits[k].t, std::uint32_t(hits[k].prim.kind), hits[k].prim.index};
    }
  }
}

#ifdef RAYGRID_HAVE_EMBREE
template <class RayHitN, int W>
void embreePass(const EmbreeScene& em, const PacketRays& p, bool shadow, std::size_t& hitsOut) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  std::size_t found = 0;
  alignas(64) int valid[W];
  for (std::size_t q = 0; q < p.valid.size(); ++q) {
    alignas(64) RayHitN rh;
    for (int k = 0; k < W; ++k) {
      const std::size_t i = q * W + std::size_t(k);
      valid[k] = (p.valid[q] >> k & 1) ? -1 : 0;
      setEmbreeLane(rh, k, p.rays[i], p.tmax[i], 0);
    }
    if constexpr (W == 8) {
      if (shadow)
        rtcOccluded8(valid, em.handle(), &context, &rh.ray);
      else
        rtcIntersect8(valid, em.handle(), &context, &rh);
    } else {
      if (shadow)
        rtcOccluded16(valid, em.handle(), &context, &rh.ray);
      else
        rtcIntersect16(valid, em.handle(), &context, &rh);
    }
    for (int k = 0; k < W; ++k)
      if (valid[k]) found += shadow ? rh.ray.tfar[k] < 0 : rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
  }
  hitsOut = found;
}
#endif

int run(int argc, char** argv) {
  int res = 512, repeat = 3;
  std::string only;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--res" && i + 1 < argc)
      res = std::atoi(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else if (a.starts_with("--")) {
      std::fprintf(stderr, "packet_bench: unknown option %s\n", a.c_str());
      return 2;
    } else
      files.push_back(a);
  }
  const bool onlyKnown =
      only.empty() || only == "primary8" || only == "shadow8" || only == "primary16" || only == "shadow16";
  if (files.empty() || res < 4 || repeat < 1 || !onlyKnown) {
    std::fprintf(stderr,
                 "usage: packet_bench [--res N] [--repeat R] [--only primary8|shadow8|primary16|shadow16] scene "
                 "files...\n");
    return 2;
  }
  int failures = 0;
  std::printf("%-16s %-8s %6s %9s %9s %9s %9s %9s  (Mrays/s, %dx%d, best of %d, one thread)\n", "scene", "rays",
              "single", "rg 4x2", "rg 4x4", "em 4x2", "em 4x4", "rg/em", res, res, repeat);
  for (const std::string& path : files) {
    const SceneDesc desc = loadScene(path);
    const World world = World::build(desc);
    const Camera cam(desc.hasCamera ? desc.camera : frameBox(world.bounds()), res, res);
    Vec3 light = cam.desc().eye;
    if (!desc.lights.empty())
      light = desc.lights[0].kind == LightKind::Directional ? world.bounds().center() - desc.lights[0].direction * 1e6
                                                            : desc.lights[0].position;
#ifdef RAYGRID_HAVE_EMBREE
    const EmbreeScene embree(world);
#endif
    const std::string name = std::filesystem::path(path).stem().string();
    for (const bool shadow : {false, true}) {
      if (!only.empty() && only.starts_with("shadow") != shadow) continue;
      PacketRays blocks[2] = {primaryBlocks(cam, res, 4, 2), primaryBlocks(cam, res, 4, 4)};
      if (shadow)
        for (auto& b : blocks) b = shadowBlocks(world, b, light);
      double mrays[5] = {0, 0, 0, 0, 0};
      const std::vector<Answer> single = singleAnswers(world, blocks[0], shadow);
      if (only.empty())
        mrays[0] =
            double(blocks[0].count) / bestOf(repeat, [&] { (void)singleAnswers(world, blocks[0], shadow); }) * 1e-6;
      for (int b = 0; b < 2; ++b) {
        if (!only.empty() && only.ends_with("16") != (b == 1)) continue;
        const std::vector<Answer> reference = b == 0 ? single : singleAnswers(world, blocks[b], shadow);
        std::vector<Answer> answers(reference.size());
        TraversalStats stats;
        packetPass(world, blocks[b], shadow, &answers, &stats);
        if (std::getenv("PACKET_BENCH_STATS"))
          std::printf("  %d-ray: %.1f cells, %.1f tests per ray\n", blocks[b].width,
                      double(stats.cellsVisited) / double(blocks[b].count),
                      double(stats.primTests) / double(blocks[b].count));
        std::size_t differ = 0;
        for (std::size_t i = 0; i < answers.size(); ++i) differ += !(answers[i] == reference[i]);
        if (differ) {
          std::printf("%s %s %d-ray packets: %zu answers differ from single rays\n", name.c_str(),
                      shadow ? "shadow" : "primary", blocks[b].width, differ);
          ++failures;
        }
        mrays[1 + b] =
            double(blocks[b].count) / bestOf(repeat, [&] { packetPass(world, blocks[b], shadow, nullptr); }) * 1e-6;
      }
#ifdef RAYGRID_HAVE_EMBREE
      std::size_t sink = 0;
      if (only.empty()) {
        mrays[3] = double(blocks[0].count) /
                   bestOf(repeat * 2, [&] { embreePass<RTCRayHit8, 8>(embree, blocks[0], shadow, sink); }) * 1e-6;
        mrays[4] = double(blocks[1].count) /
                   bestOf(repeat * 2, [&] { embreePass<RTCRayHit16, 16>(embree, blocks[1], shadow, sink); }) * 1e-6;
      }
#endif
      std::printf("%-16s %-8s %6.2f %9.2f %9.2f %9.2f %9.2f %4.2f/%4.2f\n", name.c_str(), shadow ? "shadow" : "primary",
                  mrays[0], mrays[1], mrays[2], mrays[3], mrays[4], mrays[3] > 0 ? mrays[3] / mrays[1] : 0,
                  mrays[4] > 0 ? mrays[4] / mrays[2] : 0);
      std::fflush(stdout);
    }
  }
  return failures ? 1 : 0;
}

}  // namespace
}  // namespace raygrid

int main(int argc, char** argv) {
  try {
    return raygrid::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "packet_bench: %s\n", e.what());
    return 1;
  }
}
