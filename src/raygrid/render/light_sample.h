// Sampling a light from a shading point: the direction and distance of the shadow ray and the
// intensity it carries. A light with a radius is a sphere sampled over its subtended cone.
#pragma once

#include "raygrid/math/vec3.h"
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

LightView viewLight(const PreparedLight& light, const Vec3& p);

// u: two uniform numbers in [0,1) (stratified by the caller), read only for a sphere light.
// view: viewLight's answer for the same point, valid.
//
// A sphere light keeps the colour and attenuation of its centre and spreads its direction over
// the cone it subtends, uniformly in solid angle, with the weight 2/(1 + cos α). That weight
// makes the mean of max(0, n·l) over the cone equal to cos θ of the centre whenever the sphere
// is above the horizon, which is the exact irradiance of a uniform sphere — so a sphere light
// and a point light of the same colour light an unoccluded surface identically.
LightSample sampleLight(const PreparedLight& light, const LightView& view, Vec2 u);

// colour / (ca + la·d + qa·d²); a non-positive denominator (a malformed light) means no falloff.
double attenuation(const LightDesc& light, double d);

}  // namespace raygrid
