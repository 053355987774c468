// Shader: what happens to a ray popped off the queue. An object ray is traced and its hit asks
// for shadow, reflection and refraction children; a shadow ray that reaches its light adds its colour.
#pragma once

#include <vector>

#include "raygrid/accel/world.h"
#include "raygrid/render/camera.h"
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
  // Answers up to Grid::kWidePacketSize queued shadow rays in one packet (their shadowAnswer), so
  // that process() then only adds what reaches the light; the same answers as one by one.
  void answerShadows(QueuedRay* const* rays, int count, RenderStats& stats) const;

 private:
  void shadeHit(const QueuedRay& r, const Hit& h, RayQueue& q, Color& pixelSum, double cutoff,
                RenderStats& stats) const;
  void traceShadow(const QueuedRay& r, Color& pixelSum, RenderStats& stats) const;
  Color textureAt(const MaterialDesc& m, const SurfacePoint& sp) const;

  const World& m_world;
  RenderSettings m_settings;
  PixelFootprint m_footprint;
  World::SurfaceUv m_surfaceUv;         // what a hit's surface point needs for the texture lookups
  Color m_ambient;                      // scene ambient plus every light's own ambient term
  std::vector<PreparedLight> m_lights;  // per light, overrides and the soft-shadow switch applied
  std::vector<double> m_gloss;          // per material, likewise
};

}  // namespace raygrid
