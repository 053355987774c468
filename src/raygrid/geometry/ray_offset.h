// Where a secondary ray starts: the hit point pushed off the surface along the geometric normal,
// towards the side the new ray travels, by an amount relative to the magnitude of the point.
#pragma once

#include <algorithm>
#include <cmath>

#include "raygrid/math/vec3.h"

namespace raygrid {

// Hit points are reconstructed on the surface (barycentrics, sphere reprojection, plane
// projection), so their error is a few ulps of their largest coordinate. The push is 2^-32 of
// that magnitude (~2·10⁷ ulps in double), far above the error and far below any feature size
// that matters: 40 km from the origin it is 10 µm. A fixed epsilon (surfaces stippled by self-hits) is
// wrong at one scale or another; this one scales with the coordinates.
constexpr double kRayOffsetRelative = 0x1.0p-32;

// scale: the largest coordinate magnitude of the primitive's defining data (vertices, centre
// plus radius, plane point), since the point's error comes from those, not from the point alone.
inline double rayOffsetMagnitude(const Vec3& p, double scale) {
  // The floor keeps the push non-zero for a scene shrunk around the origin (and denormal-free).
  return kRayOffsetRelative * std::max({maxComponent(vabs(p)), scale, 0x1.0p-900});
}

// ng: geometric normal of the surface (any orientation); dir: direction of the new ray.
inline Vec3 offsetRayOrigin(const Vec3& p, const Vec3& ng, const Vec3& dir, double scale) {
  const double d = rayOffsetMagnitude(p, scale);
  return dot(ng, dir) >= 0 ? p + ng * d : p - ng * d;
}

}  // namespace raygrid
