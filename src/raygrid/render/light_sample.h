// Sampling a light from a shading point: the direction and distance of the shadow ray and the
// intensity it carries. A light with a radius is a sphere sampled over its subtended cone.
#pragma once

#include <cmath>

#include "raygrid/math/ray.h"
#include "raygrid/math/sampling.h"
#include "raygrid/math/vec3.h"
#include "raygrid/render/light_lanes.h"
#include "raygrid/render/shading_power.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// What sampling needs of one light that does not depend on the shading point, computed once
// per render: the resolved radius, the spot axis and cut-off cosine, the directional direction.
struct PreparedLight {
  const LightDesc* light = nullptr;
  double radius = 0;     // the sphere radius to use (overrides applied; 0 = point light)
  double cosCutoff = 0;  // cos(light.spotCutoff), spot lights only
  Vec3 axis;             // spot: the unit direction the light travels; directional: the unit
                         // direction towards the light
  static PreparedLight make(const LightDesc& light, double radius);
  // The same constants as sampleLightLanes reads them.
  LaneLight lanes() const;
};

// The light as seen from one point, before its direction is sampled: the centre's direction
// and distance and the colour factor (attenuation × spot factor × area weight).
struct LightView {
  Vec3 toCentre;        // from the point to the centre
  Vec3 w;               // unit, towards the centre (directional: towards the light)
  double distance = 0;  // to the centre (infinity for directional)
  double factor = 1;    // attenuation × spot factor × area weight 2/(1 + cos α)
  double sinAlpha = 0;  // of the cone the sphere subtends; 0 when sampled as a point
  double cosAlpha = 1;
  bool valid = false;  // false: no contribution (outside a spot cone, degenerate)
  // Whether every direction sampleLight can give lies on or below the plane through the point
  // with normal n (n·l <= 0 for all of them), so that no sample can light it.
  bool below(const Vec3& n) const;
};

struct LightSample {
  Vec3 dir;                 // unit, from the point towards the light
  double distance = 0;      // along dir to the light's surface (infinity for directional)
  Color diffuse, specular;  // light colour × attenuation × spot factor × area weight
};

// Inline, as they are called for every light at every hit: the view then stays in registers.

// Slack of LightView::below over the cone's exact horizon: far above the rounding of a sampled
// direction (a few 10⁻¹⁶), far below any cone that lights anything.
inline constexpr double kLightBelowSlack = 1e-9;

// colour / (ca + la·d + qa·d²); a non-positive denominator (a malformed light) means no falloff.
inline double attenuation(const LightDesc& light, double d) {
  const double denom = light.constantAtten + light.linearAtten * d + light.quadraticAtten * d * d;
  // Most lights have no falloff: no division for them (1/1 is 1 exactly).
  return denom == 1 ? 1.0 : denom > 0 ? 1.0 / denom : 1.0;
}

inline bool LightView::below(const Vec3& n) const {
  const double c = dot(n, w);
  return sinAlpha > 0 ? c < -sinAlpha - kLightBelowSlack : c <= 0;
}

// The light seen from p; not valid where it gives p nothing whatever the sample.
inline LightView viewLight(const PreparedLight& l, const Vec3& p) {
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

// u: two uniform numbers in [0,1) (stratified by the caller), read only for a sphere light.
// v: viewLight's answer for the same point, valid.
//
// A sphere light keeps the colour and attenuation of its centre and spreads its direction over
// the cone it subtends, uniformly in solid angle, with the weight 2/(1 + cos α). That weight
// makes the mean of max(0, n·l) over the cone equal to cos θ of the centre whenever the sphere
// is above the horizon, which is the exact irradiance of a uniform sphere — so a sphere light
// and a point light of the same colour light an unoccluded surface identically.
inline LightSample sampleLight(const PreparedLight& l, const LightView& v, Vec2 u) {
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

// The surface a light sample shades with Phong's terms.
struct PhongPoint {
  Vec3 n;                   // unit shading normal on the side the ray came from
  Vec3 v;                   // unit, towards where the ray came from
  Color diffuse, specular;  // the material's
  double shininess = 0;
  bool specularOn = false;  // any specular channel above zero
  Color weight;             // the ray's weight × the texture's colour
};

// What a shadow ray toward sample `s` of the light carries if it reaches the light: the Phong
// terms at p, divided by `shadowRays` (the light's rays per hit) and by `probability` (of the
// light being the one sampled). False where it would carry nothing (the sample below the
// surface, or no colour), and then no shadow ray is traced.
inline bool litSample(const LightSample& s, const PhongPoint& p, int shadowRays, double probability, Color& carried) {
  const double ndotl = dot(p.n, s.dir);
  if (ndotl <= 0) return false;
  Color c = p.diffuse * s.diffuse * ndotl;
  if (p.specularOn) {
    const double rv = dot(reflect(-s.dir, p.n), p.v);
    if (rv > 0) c += p.specular * s.specular * shadingPower(rv, p.shininess);
  }
  c = p.weight * c;
  if (shadowRays > 1) c = c / double(shadowRays);  // dividing by one would change nothing
  if (probability != 1) c = c / probability;
  carried = c;
  return !(maxComponent(c) <= 0);
}

}  // namespace raygrid
