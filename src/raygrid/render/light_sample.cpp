#include "raygrid/render/light_sample.h"

#include <cmath>

#include "raygrid/math/ray.h"
#include "raygrid/math/sampling.h"
#include "raygrid/render/shading_power.h"

namespace raygrid {

namespace {

// Slack of LightView::below over the cone's exact horizon: far above the rounding of a sampled
// direction (a few 10⁻¹⁶), far below any cone that lights anything.
constexpr double kBelowSlack = 1e-9;

}  // namespace

double attenuation(const LightDesc& light, double d) {
  const double denom = light.constantAtten + light.linearAtten * d + light.quadraticAtten * d * d;
  // Most lights have no falloff: no division for them (1/1 is 1 exactly).
  return denom == 1 ? 1.0 : denom > 0 ? 1.0 / denom : 1.0;
}

PreparedLight PreparedLight::make(const LightDesc& light, double radius) {
  PreparedLight l;
  l.light = &light;
  l.radius = radius;
  l.cosCutoff = std::cos(light.spotCutoff);
  l.axis = light.kind == LightKind::Directional ? -normalize(light.direction) : normalize(light.direction);
  return l;
}

bool LightView::below(const Vec3& n) const {
  const double c = dot(n, w);
  return sinAlpha > 0 ? c < -sinAlpha - kBelowSlack : c <= 0;
}

LightView viewLight(const PreparedLight& l, const Vec3& p) {
  const LightDesc& light = *l.light;
  LightView v;
  if (light.kind == LightKind::Directional) {
    v.w = l.axis;
    v.distance = kInfinity;
    v.valid = true;
    return v;
  }
  v.toCentre = light.position - p;
  const double d = length(v.toCentre);
  if (d == 0) return v;
  v.distance = d;
  v.w = v.toCentre / d;
  double factor = attenuation(light, d);
  if (light.kind == LightKind::Spot) {
    const double cosTheta = dot(-v.w, l.axis);
    if (cosTheta < l.cosCutoff) return v;
    factor *= light.spotDropoff == 0 ? 1.0 : shadingPower(std::max(0.0, cosTheta), light.spotDropoff);
  }
  if (l.radius > 0 && d > l.radius) {
    v.sinAlpha = l.radius / d;
    v.cosAlpha = std::sqrt(std::max(0.0, 1 - v.sinAlpha * v.sinAlpha));
    factor *= 2.0 / (1.0 + v.cosAlpha);
  }
  v.factor = factor;
  v.valid = true;
  return v;
}

LightSample sampleLight(const PreparedLight& l, const LightView& v, Vec2 u) {
  const LightDesc& light = *l.light;
  LightSample s;
  if (light.kind == LightKind::Directional) {
    s.dir = v.w;
    s.distance = kInfinity;
    s.diffuse = light.diffuse;
    s.specular = light.specular;
    return s;
  }
  if (v.sinAlpha > 0) {
    s.dir = Frame::fromZ(v.w).toWorld(sampleConeUniform(u.x, u.y, v.cosAlpha));
    // Distance to the near side of the sphere along dir.
    const double tca = dot(v.toCentre, s.dir);
    const double d2 = v.distance * v.distance - tca * tca;
    s.distance = tca - std::sqrt(std::max(0.0, l.radius * l.radius - d2));
  } else {
    s.dir = v.w;
    s.distance = v.distance;
  }
  s.diffuse = light.diffuse * v.factor;
  s.specular = light.specular * v.factor;
  return s;
}

}  // namespace raygrid
