#include "raygrid/render/shader.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <new>

#include "raygrid/geometry/ray_offset.h"
#include "raygrid/math/sampling.h"
#include "raygrid/render/light_lanes.h"
#include "raygrid/render/light_sample.h"
#include "raygrid/render/shading_power.h"

namespace raygrid {

namespace {

// Random dimensions of one object ray's stream. Children get their own streams.
constexpr std::uint32_t kDimLight = 0;             // 2 per (light, shadow ray)
constexpr std::uint32_t kDimGloss = 1024;          // 2 per glossy ray
constexpr std::uint32_t kDimLightPick = 1u << 30;  // the light picked, when one is

// With one light picked per hit, this share of the choice is uniform over the lights that can
// light the point, the rest in proportion to their unshadowed contributions.
constexpr double kUniformLightShare = 0.1;

// A shadow ray passes at most this many transmissive surfaces before it is given up as dark.
constexpr int kMaxShadowCrossings = 64;

double maxChannel(const Color& c) { return maxComponent(c); }
double channelSum(const Color& c) { return c.x + c.y + c.z; }

// Keeps a direction on the side of the facing geometric normal: shading normals and gloss
// can tilt a reflection below the surface, where it would only hit the surface itself.
Vec3 keepAbove(Vec3 dir, const Vec3& facingNg) {
  const double below = dot(dir, facingNg);
  if (below < 0) dir = normalize(dir - 2 * below * facingNg);
  return dir;
}

}  // namespace

Shader::Shader(const World& world, const RenderSettings& settings, const PixelFootprint& footprint)
    : m_world(world), m_settings(settings), m_footprint(footprint) {
  // textureAt reads a footprint only for trilinear lookups with a pixel's angle.
  const bool footprints = settings.textureFilter == TextureFilter::Trilinear && footprint.radiansPerPixel > 0;
  m_surfaceUv = footprints ? World::SurfaceUv::WhenTextured : World::SurfaceUv::WhenTexturedUnfiltered;
  m_ambient = world.ambient();
  for (const auto& l : world.lights()) {
    m_ambient += l.ambient;
    double r = settings.lightRadius >= 0 ? settings.lightRadius : l.radius;
    if (!settings.softShadows || l.kind == LightKind::Directional) r = 0;
    m_lights.push_back(PreparedLight::make(l, r));
  }
  // Light sampling in lanes where the processor has them and every exponent it takes is one that
  // shadingPower squares (a spot light's drop-off; per material, the shininess).
  const auto squared = [](double e) { return e >= 0 && e <= kMaxSquaredExponent && e == std::floor(e); };
  bool lanes = settings.lightLanes && lightLanesAvailable() && settings.lightSampling == LightSampling::All &&
               settings.shadowRaysPerLight <= kMaxLaneShadowRays;
  for (const auto& l : m_lights) {
    const LightDesc& d = *l.light;
    if (d.kind == LightKind::Spot && !squared(d.spotDropoff)) lanes = false;
    m_laneLights.push_back(l.lanes());
  }
  if (!lanes) m_laneLights.clear();
  for (const auto& m : world.materials()) m_lanesForMaterial.push_back(squared(m.shininess));
  // A crossing's attenuation is the material's transmission times textureAt, which is one
  // exactly for a material without a texture.
  bool glassInLanes = shapeLanesAvailable() && settings.lightLanes && !world.roundGlass().empty();
  for (const auto& g : world.roundGlass()) {
    const MaterialDesc& m = world.materials()[std::size_t(g.material)];
    glassInLanes &= m.texture < 0 || m.texture >= int(world.textures().size());
    m_glassSpheres.push_back({{g.centre.x, g.centre.y, g.centre.z},
                              g.radius,
                              g.offsetScale,
                              {m.transmission.x, m.transmission.y, m.transmission.z}});
  }
  if (!glassInLanes) m_glassSpheres.clear();
  // A packet's answer is then final: clear (with what reaches the light) or opaque.
  m_answersFinal = !world.anyTransmissive() || (settings.anyHitShadows && !m_glassSpheres.empty());
  m_answeredShadow.kind = RayKind::Shadow;
  m_answeredShadow.shadowAnswer = std::int8_t(ShadowOcclusion::Clear);
  m_answeredShadow.packetHit = QueuedRay::kTraceAlone;
  for (const auto& m : world.materials()) {
    double g = (settings.gloss >= 0 && m.hasReflection()) ? settings.gloss : m.gloss;
    if (!settings.glossy) g = 0;
    m_gloss.push_back(g);
  }
}

Color Shader::textureAt(const MaterialDesc& m, const SurfacePoint& sp) const {
  if (m.texture < 0 || !sp.hasUv || m.texture >= int(m_world.textures().size())) return Color(1.0);
  const std::size_t k = std::size_t(m.texture);
  if (m_settings.textureFilter == TextureFilter::Bilinear || m_footprint.radiansPerPixel <= 0 || sp.uvPerUnit <= 0)
    return m_world.textures()[k].image.bilinear(sp.uv.x, sp.uv.y);
  // The pixel's footprint on the surface, stretched by the slant at which the eye sees it.
  const Vec3 toEye = m_footprint.eye - sp.p;
  const double distance = length(toEye);
  const double slant = std::max(std::abs(dot(toEye, sp.ng)) / std::max(distance, 1e-300), 1e-3);
  const double width = distance * m_footprint.radiansPerPixel / slant * sp.uvPerUnit;
  return m_world.mipMaps()[k].trilinear(sp.uv.x, sp.uv.y, width);
}

void Shader::process(const QueuedRay& r, RayQueue& q, Color& pixelSum, double cutoff, RenderStats& stats) const {
  ++stats.rays[int(r.kind)];
  if (r.kind == RayKind::Shadow) {
    traceShadow(r, pixelSum, stats);
    return;
  }
  const auto hit = m_world.intersect(r.ray, r.tmax, &stats.traversal);
  if (!hit) {
    pixelSum += r.weight * m_world.background();
    return;
  }
  shadeHit(r, *hit, q, pixelSum, cutoff, stats);
}

void Shader::processTraced(const QueuedRay& r, const Hit* hit, RayQueue& q, Color& pixelSum, double cutoff,
                           RenderStats& stats) const {
  ++stats.rays[int(r.kind)];
  if (!hit) {
    pixelSum += r.weight * m_world.background();
    return;
  }
  shadeHit(r, *hit, q, pixelSum, cutoff, stats);
}

void Shader::answerShadows(QueuedRay* const* rays, int count, RenderStats& stats) const {
  // Without any-hit shadows a scene with glass walks every shadow ray nearest first: nothing to answer.
  if (m_world.anyTransmissive() && !m_settings.anyHitShadows) return;
  const int n = std::min(count, Grid::kWidePacketSize);
  RayLanes lanes;
  alignas(64) double weight[3][RayLanes::kWidth], reaching[3][RayLanes::kWidth];
  for (int k = 0; k < n; ++k) {
    const QueuedRay& r = *rays[k];
    for (int a = 0; a < 3; ++a) {
      lanes.o[a][k] = r.ray.origin[a];
      lanes.d[a][k] = r.ray.dir[a];
      weight[a][k] = r.weight[a];
    }
    lanes.tmax[k] = r.tmax;
  }
  // The rest of the lanes a packet of n reads repeat the first ray: finite values, masked off.
  for (int k = n; k < (n > Grid::kPacketSize ? Grid::kWidePacketSize : Grid::kPacketSize); ++k) {
    for (int a = 0; a < 3; ++a) {
      lanes.o[a][k] = lanes.o[a][0];
      lanes.d[a][k] = lanes.d[a][0];
      weight[a][k] = weight[a][0];
    }
    lanes.tmax[k] = lanes.tmax[0];
  }
  ShadowOcclusion answer[Grid::kWidePacketSize];
  const unsigned crossed = answerShadowPacket({&lanes, weight, (1u << n) - 1, answer, reaching}, stats);
  for (int k = 0; k < n; ++k) rays[k]->shadowAnswer = std::int8_t(answer[k]);
  for (unsigned m = crossed; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    if (answer[k] == ShadowOcclusion::Clear) rays[k]->weight = {reaching[0][k], reaching[1][k], reaching[2][k]};
  }
}

unsigned Shader::answerShadowPacket(const ShadowPacket& p, RenderStats& stats) const {
  const RayLanes& rays = *p.rays;
  const unsigned todo = p.todo;
  const bool single = std::popcount(todo) <= kSingleShadowRays;
  const auto rayAt = [&](int k) {
    return Ray{{rays.o[0][k], rays.o[1][k], rays.o[2][k]}, {rays.d[0][k], rays.d[1][k], rays.d[2][k]}};
  };
  if (m_glassSpheres.empty()) {
    if (single) {
      for (unsigned m = todo; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        const Ray r = rayAt(k);
        p.answer[k] = m_world.anyTransmissive() ? m_world.shadowOcclusion(r, rays.tmax[k], &stats.traversal)
                      : m_world.occluded(r, rays.tmax[k], &stats.traversal) ? ShadowOcclusion::Opaque
                                                                            : ShadowOcclusion::Clear;
      }
    } else if (m_world.anyTransmissive()) {
      m_world.shadowOcclusionLanes(rays, todo, p.answer, &stats.traversal);
    } else {
      const unsigned occluded = m_world.occludedLanes(rays, todo, &stats.traversal);
      for (unsigned m = todo; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        p.answer[k] = occluded >> k & 1 ? ShadowOcclusion::Opaque : ShadowOcclusion::Clear;
      }
    }
    return 0;
  }
  // Round glass: the opaque walk first, then every ray it leaves walks the glass here, in lanes,
  // as traceShadow would one by one (a ray that meets none reaches the light as it was): each then
  // carries what reaches the light (answered clear) or nothing (answered opaque).
  unsigned blocked = 0;
  if (single) {
    for (unsigned m = todo; m; m &= m - 1) {
      const int k = std::countr_zero(m);
      if (m_world.occludedOpaque(rayAt(k), rays.tmax[k], &stats.traversal)) blocked |= 1u << k;
    }
  } else {
    blocked = m_world.occludedOpaqueLanes(rays, todo, &stats.traversal);
  }
  for (unsigned m = todo; m; m &= m - 1) p.answer[std::countr_zero(m)] = ShadowOcclusion::Opaque;
  const unsigned open = todo & ~blocked;
  if (open == 0) return 0;
  unsigned walks = 0, crossed = 0;
  const unsigned reached = crossGlassSpheres(m_glassSpheres.data(), int(m_glassSpheres.size()), rays, open,
                                             kMaxShadowCrossings, p.weight, p.reaching, walks, crossed);
  // A ray's first glass test counts as the test for any glass on it (World::shadowOcclusion's),
  // its later ones as walks (intersectTransmissive's).
  stats.traversal.rays += walks - unsigned(std::popcount(open));
  stats.traversal.primTests += walks * m_world.transmissiveTestsPerWalk();
  for (unsigned m = reached & open; m; m &= m - 1) p.answer[std::countr_zero(m)] = ShadowOcclusion::Clear;
  return crossed;
}

void Shader::traceShadow(const QueuedRay& r, Color& pixelSum, RenderStats& stats) const {
  // Any-hit answers (here, or before in a packet) unless the nearest-first walk over everything
  // is asked for in a scene with glass; Transmissive then means that only transmissive surfaces
  // lie on the ray, so the walk below needs none of the rest.
  const bool anyHit = r.shadowAnswer >= 0 || !m_world.anyTransmissive() || m_settings.anyHitShadows;
  if (anyHit) {
    ShadowOcclusion o;
    if (r.shadowAnswer >= 0)
      o = ShadowOcclusion(r.shadowAnswer);
    else if (!m_world.anyTransmissive())
      o = m_world.occluded(r.ray, r.tmax, &stats.traversal) ? ShadowOcclusion::Opaque : ShadowOcclusion::Clear;
    else
      o = m_world.shadowOcclusion(r.ray, r.tmax, &stats.traversal);
    if (o == ShadowOcclusion::Clear) pixelSum += r.weight;
    if (o != ShadowOcclusion::Transmissive) return;
  }
  // Transmissive occluders attenuate by their transmission at every surface crossed, walked
  // nearest first from an origin offset past each.
  Ray ray = r.ray;
  double tmax = r.tmax;
  Color w = r.weight;
  const Vec3 target = std::isfinite(tmax) ? ray.at(tmax) : Vec3{};
  for (int i = 0; i < kMaxShadowCrossings; ++i) {
    const auto hit = anyHit ? m_world.intersectTransmissive(ray, tmax, &stats.traversal)
                            : m_world.intersect(ray, tmax, &stats.traversal);
    if (!hit) {
      pixelSum += w;
      return;
    }
    const SurfacePoint sp = m_world.surface(ray, *hit, m_surfaceUv);
    const MaterialDesc& m = m_world.materials()[std::size_t(sp.material)];
    if (!m.hasTransmission()) return;
    w *= m.transmission * textureAt(m, sp);
    if (maxChannel(w) <= 0) return;
    ray.origin = offsetRayOrigin(sp.p, sp.ng, ray.dir, sp.offsetScale);
    if (std::isfinite(tmax)) tmax = dot(target - ray.origin, ray.dir);
  }
}

Vec2 Shader::lightUniforms(const QueuedRay& r, std::size_t k, int j) const {
  // Strata over the pixel's samples (and this light's shadow rays), in a per-pixel order.
  const auto spp = std::uint32_t(std::max(1, m_settings.spp));
  const auto shadowRays = std::uint32_t(std::max(1, m_settings.shadowRaysPerLight));
  const std::uint32_t n = spp * shadowRays;
  // One stratum (n = 1) needs no permutation, nor its key.
  const std::uint32_t stratum = n <= 1 ? 0
                                       : permuteIndex(r.sample * shadowRays + std::uint32_t(j), n,
                                                      mix64(r.pixelKey ^ (k + 1) * 0x9E3779B97F4A7C15ull ^ r.depth));
  const std::uint32_t dim = kDimLight + 2 * std::uint32_t(k * shadowRays + std::uint32_t(j));
  return stratified2D(stratum, n, r.rng.uniform(dim), r.rng.uniform(dim + 1));
}

void Shader::pushShadow(const QueuedRay& r, std::size_t k, const Ray& ray, double distance, const Color& carried,
                        RayQueue& q) const {
  QueuedRay& s = q.pushCopy(r);  // copied once, into the queue, and changed there
  s.kind = RayKind::Shadow;
  s.light = std::uint16_t(k);
  s.ray = ray;
  s.tmax = distance;
  s.weight = carried;
}

Shader::ShadingPoint Shader::beginShading(const QueuedRay& r, const Hit& h, Color& pixelSum) const {
  ShadingPoint s{m_world.surface(r.ray, h, m_surfaceUv), nullptr, {}, false, {}};
  finishShading(r, s, pixelSum);
  return s;
}

void Shader::finishShading(const QueuedRay& r, ShadingPoint& s, Color& pixelSum) const {
  const SurfacePoint& sp = s.sp;
  const MaterialDesc& m = m_world.materials()[std::size_t(sp.material)];
  s.m = &m;
  const Vec3 d = r.ray.dir;
  s.entering = dot(d, sp.ng) < 0;
  s.ngFacing = s.entering ? sp.ng : -sp.ng;
  const Color w = r.weight * textureAt(m, sp);
  s.phong =
      PhongPoint{s.entering ? sp.ns : -sp.ns, -d, m.diffuse, m.specular, m.shininess, maxChannel(m.specular) > 0, w};
  pixelSum += w * (m.emissive + m.ambient * m_ambient);
}

// Flattened: one function again, as it was before its stages served the lanes too (split, the
// one-by-one path took 6–7 % longer a frame).
[[gnu::flatten]] void Shader::shadeHit(const QueuedRay& r, const Hit& h, RayQueue& q, Color& pixelSum, double cutoff,
                                       RenderStats& stats) const {
  (void)stats;
  const ShadingPoint s = beginShading(r, h, pixelSum);
  sampleLights(r, s, q);
  pushChildren(r, s, q, cutoff);
}

void Shader::processTracedInLanes(const TracedRay* rays, int count, RenderStats& stats) const {
  // Constructed as each is shaded: zeroing sixteen of them first cost more than the lanes saved.
  union Points {
    Points() {}
    ShadingPoint at[kLaneBatch];
  } storage;
  ShadingPoint* points = storage.at;
  // The points in lanes, group by group of HitLanes::kWidth; lane L is lane L % kWidth of group
  // L / kWidth.
  constexpr int kW = HitLanes::kWidth, kGroups = kLaneBatch / kW;
  HitLanes lanes[kGroups];
  int rayOf[kLaneBatch];  // the ray of lane L
  int used = 0;
  // Shadow rays are answered here when a packet's answer is final (answerInPlace). The lanes
  // whose queue is empty add the answers to their sums at once: their rays would be the next
  // popped, one after the other, each adding what it answers, so the sum gets the same additions
  // in the same order.
  unsigned direct = 0;
  const int shadowRays = std::max(1, m_settings.shadowRaysPerLight);
  // The surface points first, in a loop of their own: their square roots and divisions then
  // overlap instead of each waiting behind the previous hit's shading.
  for (int i = 0; i < count; ++i)
    if (rays[i].hit)
      new (&points[i])
          ShadingPoint{m_world.surface(rays[i].ray->ray, *rays[i].hit, m_surfaceUv), nullptr, {}, false, {}};
  for (int i = 0; i < count; ++i) {
    const TracedRay& t = rays[i];
    ++stats.rays[int(t.ray->kind)];
    if (!t.hit) {
      *t.sum += t.ray->weight * m_world.background();
      continue;
    }
    finishShading(*t.ray, points[i], *t.sum);
    const ShadingPoint& s = points[i];
    if (m_laneLights.empty() || !m_lanesForMaterial[std::size_t(s.sp.material)]) {
      sampleLights(*t.ray, s, *t.queue);
      continue;
    }
    const int lane = used++;
    HitLanes& g = lanes[lane / kW];
    const int k = g.count++;
    rayOf[lane] = i;
    for (int a = 0; a < 3; ++a) {
      g.p[a][k] = s.sp.p[a];
      g.ng[a][k] = s.sp.ng[a];
      g.n[a][k] = s.phong.n[a];
      g.v[a][k] = s.phong.v[a];
      g.diffuse[a][k] = s.phong.diffuse[a];
      g.specular[a][k] = s.phong.specular[a];
      g.weight[a][k] = s.phong.weight[a];
    }
    g.offset[k] = rayOffsetMagnitude(s.sp.p, s.sp.offsetScale);
    g.shininess[k] = std::int64_t(s.phong.shininess);
    g.rngKey[k] = t.ray->rng.key;
    if (s.phong.specularOn) g.specularOn |= 1u << k;
    if (m_answersFinal && t.queue->empty()) direct |= 1u << lane;
  }
  if (used > 0) {
    const int groups = (used + kW - 1) / kW;
    for (int gi = 0; gi < groups; ++gi) {
      HitLanes& g = lanes[gi];
      g.shadowRays = shadowRays;
      // Unused lanes repeat the first point: finite values, masked off.
      for (int k = g.count; k < kW; ++k) {
        for (int a = 0; a < 3; ++a) {
          g.p[a][k] = g.p[a][0];
          g.ng[a][k] = g.ng[a][0];
          g.n[a][k] = g.n[a][0];
          g.v[a][k] = g.v[a][0];
          g.diffuse[a][k] = g.diffuse[a][0];
          g.specular[a][k] = g.specular[a][0];
          g.weight[a][k] = g.weight[a][0];
        }
        g.offset[k] = g.offset[0];
        g.shininess[k] = 0;
        g.rngKey[k] = g.rngKey[0];
      }
    }
    // Light by light, each light's rays in turn: every queue gets its rays in the order of
    // sampleLights' loop (the rays of one batch come from different queues).
    LaneSamples samples;
    const bool oneStratum = std::max(1, m_settings.spp) * shadowRays <= 1;
    for (std::size_t light = 0; light < m_laneLights.size(); ++light) {
      const LaneLight& l = m_laneLights[light];
      unsigned any = 0;
      for (int gi = 0; gi < groups; ++gi) {
        const HitLanes& g = lanes[gi];
        const int first = gi * kW;
        for (int j = 0; j < shadowRays; ++j) {
          LightLaneSamples& ls = samples.at[j];
          // Drawn for every point of a sphere light; read only where the light can light it, and
          // drawing them changes nothing else.
          if (l.radius > 0 && oneStratum) {
            // lightUniforms with one stratum: the stream's two numbers, in lanes.
            const std::uint32_t dim = kDimLight + 2 * std::uint32_t(light * std::size_t(shadowRays) + std::size_t(j));
            uniformLanes(g.rngKey, dim, ls.u[0] + first);
            uniformLanes(g.rngKey, dim + 1, ls.u[1] + first);
          } else if (l.radius > 0) {
            for (int k = 0; k < kW; ++k) {
              // Unused lanes repeat the first point's numbers, as they repeat its point.
              const Vec2 u = k < g.count ? lightUniforms(*rays[rayOf[first + k]].ray, light, j)
                                         : Vec2{ls.u[0][first], ls.u[1][first]};
              ls.u[0][first + k] = u.x;
              ls.u[1][first + k] = u.y;
            }
          }
          samples.lit[gi][j] = sampleLightLanes(l, g, ls, gi);
          any |= samples.lit[gi][j] << (gi * kW);
        }
      }
      if (m_answersFinal) {
        if (any) answerInPlace(samples, shadowRays, any, direct, rays, rayOf, stats);
        continue;
      }
      for (; any; any &= any - 1) {
        const int lane = std::countr_zero(any), gi = lane / kW, k = lane % kW;
        const TracedRay& t = rays[rayOf[lane]];
        for (int j = 0; j < shadowRays; ++j) {
          if (!(samples.lit[gi][j] >> k & 1)) continue;
          const LightLaneSamples& ls = samples.at[j];
          const RayLanes& r = ls.ray;
          const Ray ray{{r.o[0][lane], r.o[1][lane], r.o[2][lane]}, {r.d[0][lane], r.d[1][lane], r.d[2][lane]}};
          pushShadow(*t.ray, light, ray, r.tmax[lane], {ls.carried[0][lane], ls.carried[1][lane], ls.carried[2][lane]},
                     *t.queue);
        }
      }
    }
  }
  for (int i = 0; i < count; ++i)
    if (rays[i].hit) pushChildren(*rays[i].ray, points[i], *rays[i].queue, rays[i].cutoff);
}

void Shader::answerInPlace(const LaneSamples& samples, int shadowRays, unsigned lanes, unsigned direct,
                           const TracedRay* rays, const int* rayOf, RenderStats& stats) const {
  constexpr int kW = HitLanes::kWidth;
  // What reaches the light goes to the sum at once where the rays would have been popped next;
  // elsewhere it is queued where the ray would have been, answered (an opaque answer adds nothing
  // and is not queued). Each ray is counted here, or when its answer is popped.
  std::uint64_t counted = 0;
  auto settle = [&](int lane, ShadowOcclusion answer, const Color& reaching) {
    const TracedRay& t = rays[rayOf[lane]];
    const bool clear = answer == ShadowOcclusion::Clear;
    if (direct >> lane & 1) {
      ++counted;
      if (clear) *t.sum += reaching;
    } else if (clear) {
      QueuedRay& r = t.queue->pushCopy(m_answeredShadow);
      r.weight = reaching;
    } else {
      ++counted;
    }
  };
  // Each sample's rays are walked where sampleLightLanes left them, a packet per direction octant
  // (a packet walk takes one octant; BlockPackets groups its rays the same way), then each lane's
  // rays are settled in their order.
  ShadowOcclusion answer[kMaxLaneShadowRays][kLaneBatch];
  union Reaching {
    Reaching() {}
    alignas(64) double at[kMaxLaneShadowRays][3][kLaneBatch];
  } reaching;
  unsigned crossed[kMaxLaneShadowRays] = {}, lit[kMaxLaneShadowRays] = {};
  for (int j = 0; j < shadowRays; ++j) {
    for (int gi = 0; gi * kW < kLaneBatch; ++gi) lit[j] |= samples.lit[gi][j] << (gi * kW);
    lit[j] &= lanes;
    if (!lit[j]) continue;
    const LightLaneSamples& ls = samples.at[j];
    // The octants from the directions' sign masks (a group's are read where it has a lit lane:
    // only then was it sampled).
    unsigned negative[3] = {};
    for (int gi = 0; gi * kW < kLaneBatch; ++gi)
      if (lit[j] >> (gi * kW) & ((1u << kW) - 1))
        for (int a = 0; a < 3; ++a) negative[a] |= unsigned(ls.negative[gi][a]) << (gi * kW);
    for (unsigned o = 0; o < 8; ++o) {
      const unsigned inOctant = lit[j] & (o & 1 ? negative[0] : ~negative[0]) & (o & 2 ? negative[1] : ~negative[1]) &
                                (o & 4 ? negative[2] : ~negative[2]);
      if (inOctant) crossed[j] |= answerShadowPacket({&ls.ray, ls.carried, inOctant, answer[j], reaching.at[j]}, stats);
    }
  }
  for (unsigned m = lanes; m; m &= m - 1) {
    const int lane = std::countr_zero(m);
    for (int j = 0; j < shadowRays; ++j) {
      if (!(lit[j] >> lane & 1)) continue;
      const double(*w)[kLaneBatch] = crossed[j] >> lane & 1 ? reaching.at[j] : samples.at[j].carried;
      settle(lane, answer[j][lane], {w[0][lane], w[1][lane], w[2][lane]});
    }
  }
  stats.rays[int(RayKind::Shadow)] += counted;
}

void Shader::sampleLights(const QueuedRay& r, const ShadingPoint& s, RayQueue& q) const {
  const SurfacePoint& sp = s.sp;
  const MaterialDesc& m = *s.m;
  const PhongPoint& phong = s.phong;
  const Vec3& n = phong.n;
  const Vec3& v = phong.v;
  const bool specular = phong.specularOn;
  const auto spp = std::uint32_t(std::max(1, m_settings.spp));
  const int shadowRays = std::max(1, m_settings.shadowRaysPerLight);
  // Light k's shadow rays, each carrying its unshadowed contribution divided by `probability`
  // (1 when every light is sampled, the chance that k was picked when one is).
  auto sampleShadows = [&](std::size_t k, const LightView& view, double probability) {
    for (int j = 0; j < shadowRays; ++j) {
      const Vec2 u = view.sinAlpha > 0 ? lightUniforms(r, k, j) : Vec2{0.5, 0.5};
      const LightSample ls = sampleLight(m_lights[k], view, u);
      Color c;
      if (!litSample(ls, phong, shadowRays, probability, c)) continue;
      pushShadow(r, k, Ray{offsetRayOrigin(sp.p, sp.ng, ls.dir, sp.offsetScale), ls.dir}, ls.distance, c, q);
    }
  };
  if (m_settings.lightSampling == LightSampling::All) {
    for (std::size_t k = 0; k < m_lights.size(); ++k) {
      // What does not depend on the sample first: a light outside its spot cone or below the
      // horizon of every sample gets no shadow ray, and no random numbers are drawn for it.
      const LightView view = viewLight(m_lights[k], sp.p);
      if (!view.valid || view.below(n)) continue;
      sampleShadows(k, view, 1.0);
    }
  } else {
    // One light per hit, picked with a probability proportional to what it would give here
    // unshadowed, seen from its centre (Shirley, Wang and Zimmerman, "Monte Carlo techniques
    // for direct lighting calculations", 1996), mixed with a uniform pick among the lights that
    // can light the point: a sphere light whose centre is below the horizon but part of it above,
    // or a highlight the centre misses, still has a chance, and its weight stays bounded.
    constexpr std::size_t kOnStack = 32;
    double onStack[kOnStack];
    std::vector<double> onHeap;
    double* estimate = onStack;
    if (m_lights.size() > kOnStack) {
      onHeap.resize(m_lights.size());
      estimate = onHeap.data();
    }
    // The views of the first lights, kept for the one picked; left unconstructed, as building 32
    // of them a hit costs more than looking at the picked light again.
    union KeptView {
      KeptView() {}
      LightView view;
    };
    KeptView kept[kOnStack];
    LightView spare;
    double total = 0;
    int candidates = 0;
    for (std::size_t k = 0; k < m_lights.size(); ++k) {
      LightView& view = k < kOnStack ? kept[k].view : spare;
      view = viewLight(m_lights[k], sp.p);
      estimate[k] = -1;  // cannot light the point
      if (!view.valid || view.below(n)) continue;
      ++candidates;
      const LightDesc& light = *m_lights[k].light;
      double e = channelSum(m.diffuse * light.diffuse) * std::max(0.0, dot(n, view.w));
      if (specular) {
        const double rv = dot(reflect(-view.w, n), v);
        if (rv > 0) e += channelSum(m.specular * light.specular) * shadingPower(rv, m.shininess);
      }
      estimate[k] = e * view.factor;
      total += estimate[k];
    }
    if (candidates > 0) {
      const double uniformShare = total > 0 ? kUniformLightShare / candidates : 1.0 / candidates;
      const double byEstimate = total > 0 ? (1 - kUniformLightShare) / total : 0.0;
      // Stratified over the pixel's samples: at 16 samples every light's share is nearly exact.
      const std::uint32_t stratum = permuteIndex(r.sample, spp, mix64(r.pixelKey ^ 0x2545F4914F6CDD1Dull ^ r.depth));
      const double u = (double(stratum) + r.rng.uniform(kDimLightPick)) / double(spp);
      double below = 0;
      for (std::size_t k = 0; k < m_lights.size(); ++k) {
        if (estimate[k] < 0) continue;
        const double p = uniformShare + byEstimate * estimate[k];
        // The last candidate takes what rounding leaves of [0, 1).
        if (u < below + p || --candidates == 0) {
          sampleShadows(k, k < kOnStack ? kept[k].view : viewLight(m_lights[k], sp.p), p);
          break;
        }
        below += p;
      }
    }
  }
}

void Shader::pushChildren(const QueuedRay& r, const ShadingPoint& s, RayQueue& q, double cutoff) const {
  if (r.depth >= m_settings.maxDepth) return;
  const SurfacePoint& sp = s.sp;
  const MaterialDesc& m = *s.m;
  const Vec3 d = r.ray.dir;
  const Vec3& n = s.phong.n;
  const Vec3& v = s.phong.v;
  const Vec3& ngFacing = s.ngFacing;
  const Color& w = s.phong.weight;
  const bool entering = s.entering;
  const auto spp = std::uint32_t(std::max(1, m_settings.spp));

  auto pushChild = [&](RayKind kind, const Vec3& dir, const Color& weight, std::uint32_t childIndex) {
    if (maxChannel(weight) < cutoff) return;
    const Ray ray{offsetRayOrigin(sp.p, sp.ng, dir, sp.offsetScale), dir};
    const RandomStream rng = r.rng.child(childIndex);
    const auto depth = std::uint8_t(r.depth + 1);
    // Copied once, into the queue, and changed there.
    QueuedRay& c = q.pushCopy(r);
    c.kind = kind;
    c.ray = ray;
    c.tmax = kInfinity;
    c.weight = weight;
    c.depth = depth;
    c.rng = rng;
  };

  const Vec3 mirror = keepAbove(reflect(d, n), ngFacing);
  if (m.hasReflection()) {
    const double gloss = m_gloss[std::size_t(sp.material)];
    if (gloss > 0) {
      // Gloss g is the tangent of the cone's half-angle: rays spread over a disk of radius g at
      // unit distance along the mirror direction, uniformly in solid angle, stratified per pixel.
      const int count = std::max(1, m_settings.glossyRaysPerHit);
      const double cosMax = 1.0 / std::sqrt(1.0 + gloss * gloss);
      const Frame f = Frame::fromZ(mirror);
      const std::uint32_t n = spp * std::uint32_t(count);
      for (int j = 0; j < count; ++j) {
        const std::uint32_t stratum = permuteIndex(r.sample * std::uint32_t(count) + std::uint32_t(j), n,
                                                   mix64(r.pixelKey ^ 0xD1B54A32D192ED03ull ^ r.depth));
        const std::uint32_t dim = kDimGloss + 2 * std::uint32_t(j);
        const Vec2 u = stratified2D(stratum, n, r.rng.uniform(dim), r.rng.uniform(dim + 1));
        const Vec3 dir = keepAbove(f.toWorld(sampleConeUniform(u.x, u.y, cosMax)), ngFacing);
        pushChild(RayKind::Glossy, dir, w * m.specular / double(count), 1 + std::uint32_t(j));
      }
    } else {
      pushChild(RayKind::Reflection, mirror, w * m.specular, 0);
    }
  }

  if (m.hasTransmission()) {
    // Snell's law with the shading normal; entering or leaving by the geometric normal.
    const double eta = entering ? 1.0 / m.ior : m.ior;
    const double cosI = std::min(1.0, std::max(0.0, dot(v, n)));
    const double k = 1 - eta * eta * (1 - cosI * cosI);
    const Color tw = w * m.transmission;
    if (k < 0) {
      pushChild(RayKind::Reflection, mirror, tw, 100);  // total internal reflection
    } else {
      Vec3 dir = normalize(d * eta + n * (eta * cosI - std::sqrt(k)));
      if (dot(dir, ngFacing) > 0) dir = d;  // a shading normal bent it back out: go straight on
      pushChild(RayKind::Refraction, dir, tw, 101);
    }
  }
}

}  // namespace raygrid
