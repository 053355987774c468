// Sampling a light from a shading point: the direction and distance of the shadow ray and the
// intensity it carries. A light with a radius is a sphere sampled over its subtended cone.
#pragma once

#include "raygrid/math/vec3.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct LightSample {
  Vec3 dir;                 // unit, from the point towards the light
  double distance = 0;      // along dir to the light's surface (infinity for directional)
  Color diffuse, specular;  // light colour × attenuation × spot factor × area weight
  bool valid = false;       // false: no contribution (outside a spot cone, degenerate)
};

// radius: the sphere radius to use (already resolved from overrides; 0 = point light).
// u: two uniform numbers in [0,1) (stratified by the caller).
//
// A sphere light keeps the colour and attenuation of its centre and spreads its direction over
// the cone it subtends, uniformly in solid angle, with the weight 2/(1 + cos α). That weight
// makes the mean of max(0, n·l) over the cone equal to cos θ of the centre whenever the sphere
// is above the horizon, which is the exact irradiance of a uniform sphere — so a sphere light
// and a point light of the same colour light an unoccluded surface identically.
// cosCutoff: cos(light.spotCutoff), computed once per light by the caller (spot lights only).
LightSample sampleLight(const LightDesc& light, const Vec3& p, double radius, Vec2 u, double cosCutoff);

// colour / (ca + la·d + qa·d²); a non-positive denominator (a malformed light) means no falloff.
double attenuation(const LightDesc& light, double d);

}  // namespace raygrid
