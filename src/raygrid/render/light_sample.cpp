#include "raygrid/render/light_sample.h"

#include <cmath>

#include "raygrid/math/ray.h"
#include "raygrid/math/sampling.h"
#include "raygrid/render/shading_power.h"

namespace raygrid {

PreparedLight PreparedLight::make(const LightDesc& light, double radius) {
  PreparedLight l;
  l.light = &light;
  l.radius = radius;
  l.cosCutoff = std::cos(light.spotCutoff);
  l.axis = light.kind == LightKind::Directional ? -normalize(light.direction) : normalize(light.direction);
  return l;
}

LaneLight PreparedLight::lanes() const {
  const LightDesc& d = *light;
  LaneLight lane;
  for (int a = 0; a < 3; ++a) {
    lane.position[a] = d.position[a];
    lane.axis[a] = axis[a];
    lane.diffuse[a] = d.diffuse[a];
    lane.specular[a] = d.specular[a];
  }
  lane.radius = radius;
  lane.cosCutoff = cosCutoff;
  lane.spotDropoff = d.kind == LightKind::Spot ? d.spotDropoff : 0;
  lane.atten[0] = d.constantAtten;
  lane.atten[1] = d.linearAtten;
  lane.atten[2] = d.quadraticAtten;
  lane.belowSlack = kLightBelowSlack;
  lane.directional = d.kind == LightKind::Directional;
  lane.spot = d.kind == LightKind::Spot;
  return lane;
}

}  // namespace raygrid
