// Shader: what happens to a ray popped off the queue. An object ray is traced and its hit asks
// for shadow, reflection and refraction children; a shadow ray that reaches its light adds its colour.
#pragma once

#include <vector>

#include "raygrid/accel/world.h"
#include "raygrid/geometry/shape_lanes.h"
#include "raygrid/render/camera.h"
#include "raygrid/render/light_lanes.h"
#include "raygrid/render/light_sample.h"
#include "raygrid/render/ray_queue.h"
#include "raygrid/render/render_settings.h"

namespace raygrid {

class Shader {
 public:
  Shader(const World& world, const RenderSettings& settings, const PixelFootprint& footprint = {});

  // Processes one ray: adds what it contributes to `pixelSum` and pushes its children onto q.
  // cutoff: rays whose weight (max channel) falls below it are not queued.
  void process(const QueuedRay& r, RayQueue& q, Color& pixelSum, double cutoff, RenderStats& stats) const;
  // The same for a ray other than a shadow ray already traced (in a packet): hit is its nearest
  // hit or null.
  void processTraced(const QueuedRay& r, const Hit* hit, RayQueue& q, Color& pixelSum, double cutoff,
                     RenderStats& stats) const;
  // A ray already traced, with what processing it needs: its hit (null for none), the queue
  // its children go to, its pixel's sum and cut-off.
  struct TracedRay {
    const QueuedRay* ray;
    const Hit* hit;
    RayQueue* queue;
    Color* sum;
    double cutoff;
  };
  // processTraced for up to kLaneBatch rays of different queues at once: their lights
  // sampled in lanes where the processor has them (light_lanes.h). Each queue and sum gets the
  // same rays and additions in the same order as from processTraced, so the image is the same.
  static constexpr int kLaneBatch = 2 * HitLanes::kWidth;
  void processTracedInLanes(const TracedRay* rays, int count, RenderStats& stats) const;
  // Whether processTracedInLanes samples lights in lanes (else it is processTraced ray by ray).
  bool lightsInLanes() const { return !m_laneLights.empty(); }
  // process() for a shadow ray a packet answered clear or opaque, inline (the renderer calls it
  // for most of a frame's rays): false, and nothing done, for any other ray.
  bool processAnsweredShadow(const QueuedRay& r, Color& pixelSum, RenderStats& stats) const {
    if (r.kind != RayKind::Shadow || r.shadowAnswer < 0 || r.shadowAnswer == std::int8_t(ShadowOcclusion::Transmissive))
      return false;
    ++stats.rays[int(RayKind::Shadow)];
    if (r.shadowAnswer == std::int8_t(ShadowOcclusion::Clear)) pixelSum += r.weight;
    return true;
  }
  // Answers up to Grid::kWidePacketSize queued shadow rays in one packet (their shadowAnswer), so
  // that process() then only adds what reaches the light; the same answers as one by one.
  void answerShadows(QueuedRay* const* rays, int count, RenderStats& stats) const;

 private:
  // What shading a hit needs after its surface point: computed once, read by the light sampling
  // and the children.
  struct ShadingPoint {
    SurfacePoint sp;
    const MaterialDesc* m = nullptr;
    Vec3 ngFacing;  // the geometric normal on the side the ray came from
    bool entering = false;
    PhongPoint phong;
  };
  void shadeHit(const QueuedRay& r, const Hit& h, RayQueue& q, Color& pixelSum, double cutoff,
                RenderStats& stats) const;
  // The surface point, its material and texture; adds the emitted and ambient terms to pixelSum.
  ShadingPoint beginShading(const QueuedRay& r, const Hit& h, Color& pixelSum) const;
  // The same after the surface point (s.sp).
  void finishShading(const QueuedRay& r, ShadingPoint& s, Color& pixelSum) const;
  // The shadow rays of every light (or of the one picked), in light order.
  void sampleLights(const QueuedRay& r, const ShadingPoint& s, RayQueue& q) const;
  // Reflection, glossy and refraction rays.
  void pushChildren(const QueuedRay& r, const ShadingPoint& s, RayQueue& q, double cutoff) const;
  void traceShadow(const QueuedRay& r, Color& pixelSum, RenderStats& stats) const;
  Color textureAt(const MaterialDesc& m, const SurfacePoint& sp) const;
  // The two uniform numbers of shadow ray j toward light k, stratified over the pixel's samples.
  Vec2 lightUniforms(const QueuedRay& r, std::size_t k, int j) const;
  void pushShadow(const QueuedRay& r, std::size_t k, const Ray& ray, double distance, const Color& carried,
                  RayQueue& q) const;

  // Up to Grid::kWidePacketSize shadow rays answered together, read where they lie: ray k in lane k
  // of `rays` (origin, direction, the distance to the light) where bit k of `todo` is set, other
  // lanes holding anything (lanes 0–7 written whenever 8–15 hold a ray), with the weight it
  // carries in weight[a][k]. answerShadowPacket writes answer[k] for the lanes of todo and, for the
  // lanes that crossed round glass, reaching[a][k]: the weight that reaches the light.
  static constexpr int kSingleShadowRays = 4;
  struct ShadowPacket {
    const RayLanes* rays;
    const double (*weight)[RayLanes::kWidth];
    unsigned todo;
    ShadowOcclusion* answer;
    double (*reaching)[RayLanes::kWidth];  // 64-byte aligned rows
  };
  // Answers p (Clear or Opaque wherever round glass is walked in lanes, else Transmissive too);
  // returns the lanes that crossed glass. Up to kSingleShadowRays rays go one by one: a packet
  // walk's set-up costs more than that many single walks (docs/performance.md).
  unsigned answerShadowPacket(const ShadowPacket& p, RenderStats& stats) const;

  // Rays per light and hit up to which lights are sampled in lanes.
  static constexpr int kMaxLaneShadowRays = 8;
  // One light's samples from every lane group: samples.at[j] the j-th shadow rays of the batch's
  // lanes (group g in lanes 8g to 8g + 7), lit[g][j] those of group g traced. Never zeroed.
  static_assert(kLaneBatch == LightLaneSamples::kWidth);
  struct LaneSamples {
    LaneSamples() {}
    union {
      LightLaneSamples at[kMaxLaneShadowRays];
    };
    unsigned lit[kLaneBatch / HitLanes::kWidth][kMaxLaneShadowRays];
  };
  // The shadow rays of the lanes in `lanes` (a bit per lane of the batch), answered in packets.
  // Lanes in `direct` (their queue empty) add what reaches the light to their sums in order; the
  // others queue it, answered, where the rays would have gone.
  void answerInPlace(const LaneSamples& samples, int shadowRays, unsigned lanes, unsigned direct, const TracedRay* rays,
                     const int* rayOf, RenderStats& stats) const;

  const World& m_world;
  RenderSettings m_settings;
  PixelFootprint m_footprint;
  World::SurfaceUv m_surfaceUv;         // what a hit's surface point needs for the texture lookups
  Color m_ambient;                      // scene ambient plus every light's own ambient term
  std::vector<PreparedLight> m_lights;  // per light, overrides and the soft-shadow switch applied
  std::vector<double> m_gloss;          // per material, likewise
  // The glass a shadow ray crosses, for its walk in lanes (World::roundGlass, untextured); empty:
  // the walk goes ray by ray in traceShadow.
  std::vector<GlassSphere> m_glassSpheres;
  std::vector<LaneLight> m_laneLights;   // per light, for the lanes; empty: no lanes here
  std::vector<bool> m_lanesForMaterial;  // per material: its shininess allows the lanes
  bool m_answersFinal = false;           // a shadow packet's answers need no walk after it
  QueuedRay m_answeredShadow;            // a shadow ray answered clear, but for its weight
};

}  // namespace raygrid
