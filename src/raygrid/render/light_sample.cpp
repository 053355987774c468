#include "raygrid/render/light_sample.h"

#include <cmath>

#include "raygrid/math/ray.h"
#include "raygrid/math/sampling.h"
#include "raygrid/render/shading_power.h"

namespace raygrid {

double attenuation(const LightDesc& light, double d) {
  const double denom = light.constantAtten + light.linearAtten * d + light.quadraticAtten * d * d;
  return denom > 0 ? 1.0 / denom : 1.0;
}

LightSample sampleLight(const LightDesc& light, const Vec3& p, double radius, Vec2 u, double cosCutoff) {
  LightSample s;
  if (light.kind == LightKind::Directional) {
    s.dir = -normalize(light.direction);
    s.distance = kInfinity;
    s.diffuse = light.diffuse;
    s.specular = light.specular;
    s.valid = true;
    return s;
  }
  const Vec3 toCentre = light.position - p;
  const double d = length(toCentre);
  if (d == 0) return s;
  const Vec3 w = toCentre / d;
  double factor = attenuation(light, d);
  if (light.kind == LightKind::Spot) {
    const double cosTheta = dot(-w, normalize(light.direction));
    if (cosTheta < cosCutoff) return s;
    factor *= light.spotDropoff == 0 ? 1.0 : shadingPower(std::max(0.0, cosTheta), light.spotDropoff);
  }
  if (radius > 0 && d > radius) {
    const double sinAlpha = radius / d;
    const double cosAlpha = std::sqrt(std::max(0.0, 1 - sinAlpha * sinAlpha));
    s.dir = Frame::fromZ(w).toWorld(sampleConeUniform(u.x, u.y, cosAlpha));
    // Distance to the near side of the sphere along dir.
    const double tca = dot(toCentre, s.dir);
    const double d2 = d * d - tca * tca;
    s.distance = tca - std::sqrt(std::max(0.0, radius * radius - d2));
    factor *= 2.0 / (1.0 + cosAlpha);
  } else {
    s.dir = w;
    s.distance = d;
  }
  s.diffuse = light.diffuse * factor;
  s.specular = light.specular * factor;
  s.valid = true;
  return s;
}

}  // namespace raygrid
