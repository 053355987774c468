// The grid's build time and memory beside Embree's on the same triangles and spheres and the same
// number of threads: what the build is measured against (docs/performance.md, "Build time").
//
// usage: build_peer_bench [--repeat N] [--threads 1,2] [--grid-lambda L] [--grid-nested L] [--peer none]
//                         [--breakdown] scene files...
// For each scene and thread count, the best of N wall-clock times of:
//   raygrid  Grid::build at the automatic resolution (or the given densities), into fresh memory;
//   embree   rtcCommitScene alone, on a scene given the same triangles (float vertices, an index
//            buffer) and spheres (round ones as RTC_GEOMETRY_TYPE_SPHERE_POINT, ellipsoids and
//            cones as user geometry with their bounds), as the Embree peer hands them over; the
//            device is made once per thread count (threads=N) and the copies are not timed;
//            --peer none leaves it out (to count the build's instructions with perf stat).
// Memory: raygrid's triangle and sphere arrays plus Grid::memoryBytes(); Embree's bytes reported
// through rtcSetDeviceMemoryMonitorFunction after the commit (its geometry buffers and the BVH).
// Planes are tested beside both structures, so neither side counts them. --breakdown adds a line
// per scene of where raygrid's bytes go (the default grid, as World builds it), with the bytes of
// its triangles and spheres were they stored as Embree's buffers store them (float).
#include <algorithm>
#include <atomic>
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
#include <embree3/rtcore.h>
#endif

#include "guarded_main.h"
#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"

namespace raygrid {
namespace {

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Measure {
  double seconds = 1e30;
  std::size_t bytes = 0;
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

Measure raygridBuild(const World& world, const GridSettings& settings, int repeat) {
  Measure m;
  for (int k = 0; k < repeat; ++k) {
    Grid grid;
    const double t0 = wallSeconds();
    grid.build(world.triangles(), world.spheres(), settings);
    m.seconds = std::min(m.seconds, wallSeconds() - t0);
    m.bytes =
        grid.memoryBytes() + world.triangles().size() * sizeof(Triangle) + world.spheres().size() * sizeof(Sphere);
  }
  return m;
}

#ifdef RAYGRID_HAVE_EMBREE
struct EmbreeBytes {
  std::atomic<std::int64_t> bytes{0};
  static bool monitor(void* self, ssize_t n, bool /*post*/) {
    static_cast<EmbreeBytes*>(self)->bytes.fetch_add(std::int64_t(n), std::memory_order_relaxed);
    return true;
  }
};

void sphereBounds(const RTCBoundsFunctionArguments* args) {
  const auto* spheres = static_cast<const Sphere* const*>(args->geometryUserPtr);
  const Box b = spheres[args->primID]->bounds();
  RTCBounds& o = *args->bounds_o;
  o.lower_x = std::nextafter(float(b.lo.x), -1e30f);
  o.lower_y = std::nextafter(float(b.lo.y), -1e30f);
  o.lower_z = std::nextafter(float(b.lo.z), -1e30f);
  o.upper_x = std::nextafter(float(b.hi.x), 1e30f);
  o.upper_y = std::nextafter(float(b.hi.y), 1e30f);
  o.upper_z = std::nextafter(float(b.hi.z), 1e30f);
}

// The scene handed to a fresh RTCScene; returns the commit's seconds and the bytes Embree holds.
Measure embreeCommit(RTCDevice device, EmbreeBytes& monitor, const World& world) {
  const std::int64_t before = monitor.bytes.load();
  RTCScene scene = rtcNewScene(device);
  const auto tris = world.triangles();
  if (!tris.empty()) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * tris.size()));
    auto* ix = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
    for (std::size_t i = 0; i < tris.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = tris[i].vertex(k);
        v[9 * i + 3 * k + 0] = float(p.x);
        v[9 * i + 3 * k + 1] = float(p.y);
        v[9 * i + 3 * k + 2] = float(p.z);
        ix[3 * i + k] = unsigned(3 * i + k);
      }
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }
  std::vector<const Sphere*> round, user;
  for (const Sphere& s : world.spheres()) (s.ellipsoid || s.cone ? user : round).push_back(&s);
  if (!round.empty()) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), round.size()));
    for (std::size_t k = 0; k < round.size(); ++k) {
      v[4 * k + 0] = float(round[k]->center.x);
      v[4 * k + 1] = float(round[k]->center.y);
      v[4 * k + 2] = float(round[k]->center.z);
      v[4 * k + 3] = float(round[k]->radius);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }
  if (!user.empty()) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(user.size()));
    rtcSetGeometryUserData(g, user.data());
    rtcSetGeometryBoundsFunction(g, sphereBounds, nullptr);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }
  const double t0 = wallSeconds();
  rtcCommitScene(scene);
  Measure m{wallSeconds() - t0, std::size_t(std::max<std::int64_t>(0, monitor.bytes.load() - before))};
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throw std::runtime_error("embree: rtcCommitScene failed");
  rtcReleaseScene(scene);
  return m;
}

Measure embreeBuild(const World& world, int threads, int repeat) {
  EmbreeBytes monitor;
  const std::string config = fmt::format("threads={}", threads);
  RTCDevice device = rtcNewDevice(config.c_str());
  if (!device) throw std::runtime_error("embree: rtcNewDevice failed");
  rtcSetDeviceMemoryMonitorFunction(device, &EmbreeBytes::monitor, &monitor);
  Measure best;
  for (int k = 0; k < repeat; ++k) {
    const Measure m = embreeCommit(device, monitor, world);
    best.seconds = std::min(best.seconds, m.seconds);
    best.bytes = m.bytes;
  }
  rtcReleaseDevice(device);
  return best;
}
#endif

int run(int argc, char** argv) {
  int repeat = 5;
  std::vector<int> threadCounts{1, 2};
  std::vector<std::string> files;
  GridSettings settings;
  bool peer = true, breakdown = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--breakdown") {
      breakdown = true;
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
        "scene files...\n");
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
      const Measure rg = raygridBuild(world, settings, repeat);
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
