// One light sampled from up to eight shading points at once, where the processor has AVX-512:
// each point's shadow ray and what it carries, exactly as viewLight, sampleLight and litSample give.
#pragma once

#include <cstdint>

#include "raygrid/geometry/shape_lanes.h"

namespace raygrid {

// Compiled for AVX-512 in light_lanes.cpp, so it includes nothing with inline functions (an
// AVX-512 copy of one could stand in for the baseline copy elsewhere): plain doubles in and out.

// One light's constants: the PreparedLight and LightDesc values that viewLight and sampleLight read.
struct LaneLight {
  double position[3];
  double axis[3];  // PreparedLight::axis
  double radius = 0;
  double cosCutoff = 0;
  double spotDropoff = 0;  // spot lights: an integer in [0, 2^20] (shadingPower by squaring)
  double atten[3];         // constant, linear, quadratic
  double diffuse[3], specular[3];
  double belowSlack = 0;  // kLightBelowSlack
  bool directional = false, spot = false;
};

// Up to eight shading points, coordinate by coordinate (the layout a vector loads): PhongPoint's
// values and the ray offset of each.
struct alignas(64) HitLanes {
  static constexpr int kWidth = 8;
  double p[3][kWidth], ng[3][kWidth];
  double offset[kWidth];  // rayOffsetMagnitude of the point
  double n[3][kWidth], v[3][kWidth];
  double diffuse[3][kWidth], specular[3][kWidth], weight[3][kWidth];
  std::int64_t shininess[kWidth];  // integers in [0, 2^20] (shadingPower by squaring)
  std::uint64_t rngKey[kWidth];    // each ray's RandomStream::key
  unsigned specularOn = 0;         // a bit per lane
  int count = 0;                   // lanes [0, count) hold points
  int shadowRays = 1;              // the light's rays per hit: what each carries is divided by it
};

// One sample of the light from each point of two groups of HitLanes (group g in lanes 8g to
// 8g + 7): its two uniform numbers in (read for a sphere light), the shadow ray out (origin, direction
// and the distance to the light, as a packet's rays), and what it carries.
struct alignas(64) LightLaneSamples {
  static constexpr int kWidth = 2 * HitLanes::kWidth;
  RayLanes ray;
  double u[2][kWidth];
  double carried[3][kWidth];
  std::uint8_t negative[2][3];  // group g, axis a: bit k set where ray.d[a][8g + k] < 0
};

// Whether the functions below run in lanes here (AVX-512 F and DQ). Without it, they must not be called.
bool lightLanesAvailable();

// RandomStream{keys[k]}.uniform(dimension) for eight keys: its mix64 in 64-bit lanes, the same bits.
void uniformLanes(const std::uint64_t* keys, std::uint32_t dimension, double* out);

// The lanes whose shadow ray is traced: those where the light can light the point (viewLight
// valid, not below the normal) and litSample is true, with offsetRayOrigin's origin. The points
// are group `group` (0 or 1) of `samples`; all eight of its lanes are written, traced or not.
unsigned sampleLightLanes(const LaneLight& light, const HitLanes& hits, LightLaneSamples& samples, int group);

}  // namespace raygrid
