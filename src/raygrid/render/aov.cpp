#include "raygrid/render/aov.h"

#include <array>
#include <cmath>

#include "raygrid/math/random.h"

namespace raygrid {

namespace {

constexpr std::array<std::string_view, 7> kNames = {"color", "depth", "cells", "tests", "normal", "albedo", "prim"};

// The material's diffuse colour times its texture at the hit, as the shader multiplies them.
Color albedoAt(const World& world, const SurfacePoint& sp) {
  const MaterialDesc& m = world.materials()[std::size_t(sp.material)];
  const auto& textures = world.textures();
  const bool textured = m.texture >= 0 && sp.hasUv && m.texture < int(textures.size());
  return textured ? m.diffuse * textures[std::size_t(m.texture)].image.bilinear(sp.uv.x, sp.uv.y) : m.diffuse;
}

}  // namespace

std::span<const std::string_view> aovNames() { return kNames; }

std::string_view aovName(Aov aov) { return kNames[std::size_t(aov)]; }

std::optional<Aov> parseAov(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return Aov(i);
  return std::nullopt;
}

Color primitiveColour(PrimRef prim) {
  const std::uint64_t h = mix64((std::uint64_t(prim.kind) << 32 | prim.index) ^ 0x5851F42D4C957F2Dull);
  // Each channel in [0.2, 1]: no hit is black, which a miss is.
  auto channel = [h](int shift) { return 0.2 + 0.8 * double((h >> shift) & 0xff) / 255.0; };
  return {channel(0), channel(8), channel(16)};
}

Color aovSample(const World& world, const Ray& ray, Aov aov, RenderStats& stats) {
  ++stats.rays[int(RayKind::Eye)];
  if (aov == Aov::Depth) {
    // Counted straight into the render's counters: no copy of its own to read.
    const auto hit = world.intersect(ray, kInfinity, &stats.traversal);
    return Color(hit ? hit->t : kInfinity);
  }
  TraversalStats counted;
  const auto hit = world.intersect(ray, kInfinity, &counted);
  stats.traversal += counted;
  switch (aov) {
    case Aov::Cells:
      return Color(double(counted.cellsVisited));
    case Aov::Tests:
      return Color(double(counted.primTests));
    default:
      break;
  }
  if (!hit) return Color(0.0);
  if (aov == Aov::Prim) return primitiveColour(hit->prim);
  const SurfacePoint sp = world.surface(ray, *hit);
  if (aov == Aov::Albedo) return albedoAt(world, sp);
  return dot(ray.dir, sp.ng) < 0 ? sp.ns : -sp.ns;  // normal
}

}  // namespace raygrid
