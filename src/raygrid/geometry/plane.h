// Infinite plane n·x = d. Planes have no bounds, so the World tests them beside the grid.
// A textured plane gets texture coordinates from a fixed frame in the plane, one repeat per unit.
#pragma once

#include <cmath>

#include "raygrid/math/ray.h"
#include "raygrid/math/sampling.h"

namespace raygrid {

struct Plane {
  Vec3 point;
  Vec3 normal{0, 1, 0};  // unit
  Frame frame() const { return Frame::fromZ(normal); }
};

[[nodiscard]] inline bool intersectPlane(const Plane& p, const Ray& r, double tmin, double tmax, double& t) {
  const double denom = dot(r.dir, p.normal);
  if (denom == 0) return false;
  t = dot(p.point - r.origin, p.normal) / denom;
  return t > tmin && t < tmax;
}

}  // namespace raygrid
