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

}  // namespace raygrid
