// Ray sets for the bench and the Embree oracle, and the comparison of two sets of results.
#include "raygrid/cli/bench_rays.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <thread>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "raygrid/geometry/ray_offset.h"
#include "raygrid/math/random.h"
#include "raygrid/math/sampling.h"
#include "raygrid/render/camera.h"

namespace raygrid {

namespace {

// offsetRayOrigin pushes by 2^-32 of the magnitude; 2^14 more is 64 float ulps.
constexpr double kFloatOffsetBoost = 0x1.0p14;

// Through a volatile float, because GCC 12.2 at -O2 and above vectorizes the x, y pair of a
// plain double(float(x)) round trip and then folds the pair away (the z lane keeps its
// conversions): the "float" scene and rays were then double in x and y, and Embree, which
// converts them, traced a different problem from raygrid's.
double roundToFloat(double x) {
  volatile float f = float(x);
  return f;
}
Vec3 toFloat(const Vec3& v) { return {roundToFloat(v.x), roundToFloat(v.y), roundToFloat(v.z)}; }

// The offset origin for a ray leaving sp in direction d, rounded to float.
Vec3 leave(const SurfacePoint& sp, const Vec3& d) {
  const double scale = std::max(maxComponent(vabs(sp.p)), sp.offsetScale) * kFloatOffsetBoost;
  return toFloat(offsetRayOrigin(sp.p, sp.ng, d, scale));
}

// The first light as "where shadow rays go": a point, or for a directional light a direction.
struct LightTarget {
  bool present = false;
  bool directional = false;
  Vec3 position, towards;
};

LightTarget firstLight(const World& world, std::string& note) {
  LightTarget t;
  if (world.lights().empty()) {
    note = "no lights: no shadow rays";
    return t;
  }
  const LightDesc& l = world.lights().front();
  t.present = true;
  if (l.kind == LightKind::Directional) {
    t.directional = true;
    t.towards = -normalize(l.direction);
    note = "shadow rays: towards the first light (directional), unbounded";
  } else {
    t.position = l.position;
    note = fmt::format("shadow rays: to the first light, a {} light at ({:.6g}, {:.6g}, {:.6g}), centre only",
                       l.kind == LightKind::Spot ? "spot" : "point", l.position.x, l.position.y, l.position.z);
  }
  return t;
}

// Per pixel: the primary ray and, when it hits, one shadow and one secondary ray. Slots of
// pixels that miss stay empty and are squeezed out afterwards, which keeps pixel order.
struct PixelRays {
  bool hit = false, shadow = false;
  std::uint32_t pixel = 0;
  Ray shadowRay, secondaryRay;
  double shadowTmax = 0;
};

}  // namespace

const char* benchRayKindName(BenchRayKind kind) {
  switch (kind) {
    case BenchRayKind::Primary:
      return "primary";
    case BenchRayKind::Shadow:
      return "shadow";
    case BenchRayKind::Secondary:
      return "secondary";
  }
  return "?";
}

BenchRays makeBenchRays(const World& world, const CameraDesc& cameraDesc, int width, int height, std::uint64_t seed) {
  BenchRays out;
  out.primary.kind = BenchRayKind::Primary;
  out.shadow.kind = BenchRayKind::Shadow;
  out.secondary.kind = BenchRayKind::Secondary;
  const LightTarget light = firstLight(world, out.lightNote);
  const Camera camera(cameraDesc, width, height);
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  out.primary.rays.resize(pixels);
  std::vector<PixelRays> perPixel(pixels);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, pixels, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const int x = int(i % std::size_t(width)), y = int(i / std::size_t(width));
          const Ray eye = camera.pixelCentreRay(x, y);
          out.primary.rays[i] = eye;
          const auto hit = world.intersect(eye, kInfinity);
          if (!hit) continue;
          PixelRays& pr = perPixel[i];
          pr.hit = true;
          pr.pixel = std::uint32_t(i);
          const SurfacePoint sp = world.surface(eye, *hit);
          const Vec3 facing = dot(sp.ng, eye.dir) > 0 ? -sp.ng : sp.ng;
          if (light.present) {
            pr.shadow = true;
            if (light.directional) {
              pr.shadowRay = Ray{leave(sp, light.towards), toFloat(light.towards)};
              pr.shadowTmax = kInfinity;
            } else {
              const Vec3 o = leave(sp, light.position - sp.p);
              pr.shadowRay = Ray{o, toFloat(light.position - o)};
              pr.shadowTmax = 1;
            }
          }
          const RandomStream rs = RandomStream::make(seed, std::uint32_t(i), 0, 1);
          const Vec3 d = Frame::fromZ(facing).toWorld(sampleCosineHemisphere(rs.uniform(0), rs.uniform(1)));
          pr.secondaryRay = Ray{leave(sp, d), toFloat(normalize(d))};
        }
      });
  out.primary.tmax.assign(pixels, kInfinity);
  out.primary.pixel.resize(pixels);
  for (std::size_t i = 0; i < pixels; ++i) out.primary.pixel[i] = std::uint32_t(i);
  for (const PixelRays& pr : perPixel) {
    if (!pr.hit) continue;
    if (pr.shadow) {
      out.shadow.rays.push_back(pr.shadowRay);
      out.shadow.tmax.push_back(pr.shadowTmax);
      out.shadow.pixel.push_back(pr.pixel);
    }
    out.secondary.rays.push_back(pr.secondaryRay);
    out.secondary.tmax.push_back(kInfinity);
    out.secondary.pixel.push_back(pr.pixel);
  }
  return out;
}

unsigned BenchPackets::mask(std::size_t p, std::size_t first, std::size_t count) const {
  unsigned m = 0;
  for (std::size_t k = 0; k < count; ++k) m |= unsigned(index[p * lanes() + first + k] != kNoRay) << k;
  return m;
}

BenchPackets makeBenchPackets(const BenchRaySet& set, int width, int height, int blockWidth, int blockHeight) {
  BenchPackets out;
  out.blockWidth = blockWidth;
  out.blockHeight = blockHeight;
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  std::vector<std::uint32_t> rayOfPixel(pixels, BenchPackets::kNoRay);
  for (std::size_t i = 0; i < set.size(); ++i) rayOfPixel[set.pixel[i]] = std::uint32_t(i);
  std::vector<std::uint32_t> lanes;
  for (int by = 0; by < height; by += blockHeight)
    for (int bx = 0; bx < width; bx += blockWidth) {
      lanes.clear();
      for (int y = by; y < by + blockHeight; ++y)
        for (int x = bx; x < bx + blockWidth; ++x)
          lanes.push_back(x < width && y < height ? rayOfPixel[std::size_t(y) * std::size_t(width) + std::size_t(x)]
                                                  : BenchPackets::kNoRay);
      const auto first =
          std::find_if(lanes.begin(), lanes.end(), [](std::uint32_t i) { return i != BenchPackets::kNoRay; });
      if (first == lanes.end()) continue;
      for (std::uint32_t i : lanes) {
        out.index.push_back(i);
        const std::uint32_t source = i != BenchPackets::kNoRay ? i : *first;
        out.rays.push_back(set.rays[source]);
        out.tmax.push_back(set.tmax[source]);
      }
    }
  return out;
}

void putWidestCornerFirst(SceneDesc& desc) {
  // Only narrow corners are moved: relabelling also changes which edge Möller–Trumbore tests as
  // u + v <= 1, and on a large quad's diagonal that opens cracks of its own (docs/performance.md,
  // "Levers tried").
  constexpr double kNarrowSine = 1.0 / 16;
  const auto sineAt = [](const TriangleDesc& t, int k) {
    const Vec3 a = t.v[(k + 1) % 3].position - t.v[k].position, b = t.v[(k + 2) % 3].position - t.v[k].position;
    const double lengths = length(a) * length(b);
    return lengths > 0 ? length(cross(a, b)) / lengths : 0.0;
  };
  for (TriangleDesc& t : desc.triangles) {
    if (sineAt(t, 0) >= kNarrowSine) continue;
    const double s1 = sineAt(t, 1), s2 = sineAt(t, 2);
    const int widest = s2 > s1 ? 2 : 1;
    if (std::max(s1, s2) > sineAt(t, 0)) std::rotate(t.v, t.v + widest, t.v + 3);
  }
}

void roundGeometryToFloat(SceneDesc& desc) {
  for (TriangleDesc& t : desc.triangles)
    for (VertexDesc& v : t.v) v.position = toFloat(v.position);
  for (SphereDesc& s : desc.spheres) {
    s.center = toFloat(s.center);
    s.radius = roundToFloat(s.radius);
  }
  for (ConeDesc& c : desc.cones) {
    c.base = toFloat(c.base);
    c.apex = toFloat(c.apex);
    c.baseRadius = roundToFloat(c.baseRadius);
    c.apexRadius = roundToFloat(c.apexRadius);
  }
  for (PlaneDesc& p : desc.planes) p.point = toFloat(p.point);
}

std::size_t countDisagreements(const BenchResults& a, const BenchResults& b, double relative) {
  std::size_t n = 0;
  const std::size_t common = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < common; ++i) {
    const bool ha = std::isfinite(a[i]), hb = std::isfinite(b[i]);
    if (ha != hb)
      ++n;
    else if (ha && std::abs(a[i] - b[i]) > relative * std::max(std::abs(a[i]), std::abs(b[i])))
      ++n;
  }
  return n + (std::max(a.size(), b.size()) - common);
}

BenchArbitration arbitrate(const World& world, const BenchRaySet& set, const BenchResults& ours,
                           const BenchResults& theirs, std::size_t limit) {
  BenchArbitration out;
  const std::size_t common = std::min({ours.size(), theirs.size(), set.size()});
  for (std::size_t i = 0; i < common && out.judged < limit; ++i) {
    if (!countDisagreements({ours[i]}, {theirs[i]})) continue;
    ++out.judged;
    const auto brute = world.intersectBruteForce(set.rays[i], set.tmax[i]);
    const double truth = !brute ? kInfinity : set.kind == BenchRayKind::Shadow ? 1.0 : brute->t;
    out.raygridWrong += countDisagreements({ours[i]}, {truth});
    out.peerWrong += countDisagreements({theirs[i]}, {truth});
  }
  return out;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        std::string s = line.substr(colon + 1);
        s.erase(0, s.find_first_not_of(" \t"));
        return s;
      }
    }
  return "unknown CPU";
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  if (!(in >> a >> b >> c)) return "unknown";
  return a + ", " + b + ", " + c;
}

int hardwareThreads() { return int(std::max(1u, std::thread::hardware_concurrency())); }

}  // namespace raygrid
