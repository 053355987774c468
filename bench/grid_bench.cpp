// Grid benchmark: render-like rays (eye, shadow, diffuse bounce) over generated and SPD scenes
// at a sweep of λ (cells per primitive), with brute force for the speedup. Feeds docs/grid.md.
//
// usage: grid_bench [--quick] [--size N] [--lambda a,b,c] [scene files...]
//   no files: the generated scenes plus the default SPD scenes found beside the repository.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "../tests/accel/grid/test_scenes.h"
#include "machine_info.h"
#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/world.h"
#include "raygrid/geometry/ray_offset.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"

namespace raygrid {
namespace {

// Thread CPU time rather than wall time: the machine is shared, and a descheduled thread
// should not count as a slow grid.
struct Clock {
  static double now() { return threadCpuSeconds(); }
};
double seconds(double a, double b) { return b - a; }
std::size_t g_sink = 0;  // results are summed here so that the optimizer keeps every query

struct BenchScene {
  std::string name;
  std::unique_ptr<World> world;  // owns the arrays for loaded scenes
  std::vector<Triangle> ownTriangles;
  std::vector<Sphere> ownSpheres;
  std::span<const Triangle> triangles;
  std::span<const Sphere> spheres;
  CameraDesc camera;
  std::vector<Vec3> lights;
};

struct BenchRay {
  Ray ray;
  double tmax;
  bool shadow;
};

BenchScene fromGenerated(testing::GeneratedScene g) {
  BenchScene s;
  s.name = g.name;
  s.ownTriangles = std::move(g.triangles);
  s.ownSpheres = std::move(g.spheres);
  s.triangles = s.ownTriangles;
  s.spheres = s.ownSpheres;
  Box b;
  for (const auto& t : s.triangles) b.extend(t.bounds());
  for (const auto& sp : s.spheres) b.extend(sp.bounds());
  // Looking at the middle of the box from a diagonal, like a user framing a model.
  const Vec3 c = b.center();
  const double r = length(b.size());
  s.camera.eye = c + normalize(Vec3{0.6, 0.5, 1.0}) * std::min(r, 6.0 * (b.hi.y - b.lo.y) + 3.0) * 0.9;
  s.camera.dir = normalize(c - s.camera.eye);
  s.camera.halfAngle = 0.45;
  s.lights = {c + Vec3{0.3, 1, 0.2} * r, c + Vec3{-1, 0.7, 0.4} * r};
  return s;
}

BenchScene fromFile(const std::string& path) {
  const SceneDesc desc = loadScene(path);
  BenchScene s;
  s.name = std::filesystem::path(path).filename().string();
  s.world = std::make_unique<World>(World::build(desc, GridSettings{{1, 1, 1}}));
  s.triangles = s.world->triangles();
  s.spheres = s.world->spheres();
  s.camera = desc.hasCamera ? desc.camera : frameBox(s.world->bounds());
  for (const auto& l : desc.lights)
    s.lights.push_back(l.kind == LightKind::Directional ? s.world->bounds().center() - l.direction * 1e6 : l.position);
  if (s.lights.empty()) s.lights.push_back(s.camera.eye);
  return s;
}

// Eye rays over a size×size image; for every eye hit, a shadow ray to each of up to two lights
// and one cosine-distributed bounce. The mix is what a Whitted/diffuse renderer asks of World.
std::vector<BenchRay> renderLikeRays(const BenchScene& s, const Grid& reference, int size) {
  std::vector<BenchRay> rays;
  const Camera cam(s.camera, size, size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const Ray eye = cam.pixelCentreRay(x, y);
      rays.push_back({eye, kInfinity, false});
      const auto h = reference.intersect(eye, kInfinity, nullptr);
      if (!h) continue;
      Vec3 p, n;
      double scale;
      if (h->prim.kind == PrimKind::Triangle) {
        const Triangle& t = s.triangles[h->prim.index];
        p = t.p0 + t.e1 * h->u + t.e2 * h->v;
        n = t.faceNormal();
        scale = std::max({maxComponent(vabs(t.p0)), maxComponent(vabs(t.vertex(1))), maxComponent(vabs(t.vertex(2)))});
      } else {
        const Sphere& sp = s.spheres[h->prim.index];
        p = sp.project(eye.at(h->t));
        n = sp.normalAt(p);
        scale = maxComponent(vabs(sp.center)) + sp.radius;
      }
      if (dot(n, eye.dir) > 0) n = -n;
      for (std::size_t l = 0; l < std::min<std::size_t>(2, s.lights.size()); ++l) {
        const Vec3 toLight = s.lights[l] - p;
        const Vec3 o = offsetRayOrigin(p, n, toLight, scale);
        rays.push_back({{o, s.lights[l] - o}, 1.0, true});
      }
      const RandomStream rs = RandomStream::make(7, std::uint32_t(y * size + x), 0, 1);
      const Frame f = Frame::fromZ(n);
      const Vec3 d = f.toWorld(sampleCosineHemisphere(rs.uniform(0), rs.uniform(1)));
      rays.push_back({{offsetRayOrigin(p, n, d, scale), d}, kInfinity, false});
    }
  return rays;
}

struct Run {
  double lambda;
  GridResolution res;
  double buildMs, traceS, mrays, memMb, cellsPerRay, testsPerRay;
};

Run trace(const BenchScene& s, const std::vector<BenchRay>& rays, GridResolution res, double lambda) {
  Grid grid;
  grid.build(s.triangles, s.spheres, GridSettings{res});
  TraversalStats stats;
  std::size_t hits = 0;
  // The machine is shared: the best of three passes is the least disturbed one.
  double t = kInfinity;
  for (int pass = 0; pass < 3; ++pass) {
    const auto t0 = Clock::now();
    for (const auto& r : rays) {
      if (r.shadow)
        hits += grid.occluded(r.ray, r.tmax, pass == 0 ? &stats : nullptr);
      else
        hits += grid.intersect(r.ray, r.tmax, pass == 0 ? &stats : nullptr).has_value();
    }
    t = std::min(t, seconds(t0, Clock::now()));
  }
  g_sink += hits;
  const double n = double(rays.size());
  return {lambda,
          grid.resolution(),
          grid.buildSeconds() * 1e3,
          t,
          n / t * 1e-6,
          grid.memoryBytes() / 1048576.0,
          stats.cellsVisited / n,
          stats.primTests / n};
}

std::vector<double> parseList(const std::string& text) {
  std::vector<double> v;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    v.push_back(std::stod(text.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return v;
}

int run(int argc, char** argv) {
  int size = 128;
  bool quick = false;
  std::vector<double> lambdas = {0.5, 1, 2, 4, 8, 16, 32};
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick")
      quick = true;
    else if (a == "--size" && i + 1 < argc)
      size = std::stoi(argv[++i]);
    else if (a == "--lambda" && i + 1 < argc)
      lambdas = parseList(argv[++i]);
    else
      files.push_back(a);
  }
  std::vector<BenchScene> scenes;
  if (files.empty()) {
    scenes.push_back(fromGenerated(testing::randomTriangles(quick ? 20000 : 100000, 0.01, 1)));
    scenes.push_back(fromGenerated(testing::denseMesh(quick ? 100 : 200, 0)));
    scenes.push_back(fromGenerated(testing::teapotInStadium(quick ? 60 : 120, 100)));
    scenes.push_back(fromGenerated(testing::randomSpheres(quick ? 5000 : 20000, 0.02, 2)));
    const std::filesystem::path spd = std::filesystem::path(RAYGRID_SOURCE_DIR) / "../shared/scenes/spd";
    for (const char* f : {"teapot_size12.nff.xz", "tetra_size8.nff.xz", "mount_size6.nff", "balls_size4.nff",
                          "gears_size4.nff.xz", "rings_size7.nff", "tree_size11.nff"})
      if (std::filesystem::exists(spd / f)) files.push_back((spd / f).string());
  }
  for (const auto& f : files) {
    try {
      scenes.push_back(fromFile(f));
    } catch (const std::exception& e) {
      fmt::print(stderr, "skipping {}: {}\n", f, e.what());
    }
  }

  std::map<double, std::vector<double>> relative;  // λ → trace time / best trace time, per scene
  for (const auto& s : scenes) {
    Grid reference;
    reference.build(s.triangles, s.spheres, GridSettings{});
    const auto rays = renderLikeRays(s, reference, size);
    fmt::print("\n## {}: {} triangles, {} spheres, {} rays; grid {}, {} outliers\n\n", s.name, s.triangles.size(),
               s.spheres.size(), rays.size(), reference.resolution().str(), reference.outliers().size());
    fmt::print(
        "| λ | resolution | build ms | MiB | Mrays/s | cells/ray | tests/ray |\n|---|---|---|---|---|---|---|\n");
    std::vector<Run> runs;
    const std::size_t gridPrims = s.triangles.size() + s.spheres.size() - reference.outliers().size();
    for (double lambda : lambdas) {
      const GridResolution res = autoResolution(reference.bounds(), gridPrims, lambda);
      runs.push_back(trace(s, rays, res, lambda));
      const Run& r = runs.back();
      fmt::print("| {} | {} | {:.1f} | {:.1f} | {:.2f} | {:.1f} | {:.1f} |\n", r.lambda, r.res.str(), r.buildMs,
                 r.memMb, r.mrays, r.cellsPerRay, r.testsPerRay);
      std::fflush(stdout);
    }
    // Cost of a small render: the build plus a million rays of this mix.
    auto cost = [&](const Run& r) { return r.buildMs * 1e-3 + r.traceS / double(rays.size()) * 1e6; };
    double best = kInfinity;
    for (const auto& r : runs) best = std::min(best, cost(r));
    for (const auto& r : runs) relative[r.lambda].push_back(cost(r) / best);

    // Brute force on a sample of the same rays, for the speedup at the automatic resolution.
    const std::size_t sample = std::min<std::size_t>(rays.size(), quick ? 300 : 2000);
    const std::size_t stride = std::max<std::size_t>(1, rays.size() / sample);
    const auto t0 = Clock::now();
    std::size_t hits = 0, n = 0;
    for (std::size_t i = 0; i < rays.size(); i += stride, ++n)
      hits += testing::bruteForce(s.triangles, s.spheres, rays[i].ray, rays[i].tmax).has_value();
    const double bruteRate = n / seconds(t0, Clock::now());
    g_sink += hits;
    const Run autoRun = trace(s, rays, GridSettings{}.resolution, autoLambda(gridPrims));
    fmt::print("\nauto {}: {:.2f} Mrays/s; brute force {:.4f} Mrays/s; speedup {:.0f}x\n", autoRun.res.str(),
               autoRun.mrays, bruteRate * 1e-6, autoRun.mrays * 1e6 / bruteRate);
    std::fflush(stdout);
  }
  fmt::print("\n## Geometric mean over scenes of (build + 10^6 rays) / best\n\n| λ | relative |\n|---|---|\n");
  for (const auto& [lambda, v] : relative) {
    double logSum = 0;
    for (double x : v) logSum += std::log(x);
    fmt::print("| {} | {:.3f} |\n", lambda, std::exp(logSum / v.size()));
  }
  return g_sink == 0 ? 1 : 0;
}

}  // namespace
}  // namespace raygrid

int main(int argc, char** argv) { return raygrid::run(argc, argv); }
