#include "raygrid/cli/stats_report.h"

#include <fmt/format.h>

namespace raygrid {

namespace {
std::string mib(std::size_t bytes) { return fmt::format("{:.2f} MiB", double(bytes) / (1024.0 * 1024.0)); }
}  // namespace

void printStats(std::FILE* out, const SceneDesc& desc, const World& world, const Renderer& renderer,
                const StatsTimes& times) {
  printStats(out, desc, world, renderer.stats(), renderer.settings(), times);
}

void printStats(std::FILE* out, const SceneDesc& desc, const World& world, const RenderStats& s,
                const RenderSettings& rs, const StatsTimes& times) {
  const char* names[] = {"eye", "shadow", "reflection", "refraction", "glossy"};
  fmt::print(out, "stats: scene {} ({} triangles, {} spheres, {} cones, {} planes, {} lights)\n", desc.sourcePath,
             desc.triangles.size(), desc.spheres.size(), desc.cones.size(), desc.planes.size(), desc.lights.size());
  fmt::print(out, "stats: image {}x{}, {} spp, {} threads (0 = all), seed {}\n", rs.width, rs.height, rs.spp,
             rs.threads, rs.seed);
  fmt::print(out, "stats: time parse {:.3f} s, build {:.3f} s (grid {:.3f} s), render {:.3f} s\n", times.parseSeconds,
             times.buildSeconds, world.grid().buildSeconds(), times.renderSeconds);
  std::string kinds;
  for (int k = 0; k < int(RayKind::Count); ++k) kinds += fmt::format(" {} {}", names[k], s.rays[k]);
  fmt::print(out, "stats: rays{} (total {})\n", kinds, s.totalRays());
  const double rays = double(s.traversal.rays);
  fmt::print(out, "stats: {:.3f} Mrays/s (all rays over render time)\n",
             times.renderSeconds > 0 ? double(s.totalRays()) / times.renderSeconds * 1e-6 : 0.0);
  fmt::print(out, "stats: grid {} ({} cells), {:.2f} cells visited and {:.2f} primitives tested per ray\n",
             world.grid().resolution().str(), world.grid().cellCount(),
             rays > 0 ? double(s.traversal.cellsVisited) / rays : 0.0,
             rays > 0 ? double(s.traversal.primTests) / rays : 0.0);
  fmt::print(out, "stats: memory geometry {}, grid {}, shadow grids {}, film {}\n", mib(world.geometryBytes()),
             mib(world.grid().memoryBytes()), mib(world.shadowGridsBytes()),
             mib(std::size_t(rs.width) * rs.height * (sizeof(Color) + sizeof(double))));
}

}  // namespace raygrid
