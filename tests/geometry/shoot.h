// The geometry tests' one way to ask a primitive for a hit: its intersect function's distance, or
// nothing, so that the tests read as expectations on an optional.
#pragma once

#include <optional>

#include "raygrid/geometry/cone.h"
#include "raygrid/geometry/plane.h"
#include "raygrid/geometry/sphere.h"

namespace raygrid {

// Each primitive's own test, chosen by overload: intersectCone, intersectPlane, intersectSphere.
inline bool intersectShape(const Cone& c, const Ray& r, double tmin, double tmax, double& t) {
  return intersectCone(c, r, tmin, tmax, t);
}
inline bool intersectShape(const Plane& p, const Ray& r, double tmin, double tmax, double& t) {
  return intersectPlane(p, r, tmin, tmax, t);
}
inline bool intersectShape(const Sphere& s, const Ray& r, double tmin, double tmax, double& t) {
  return intersectSphere(s, r, tmin, tmax, t);
}

// The hit's t in (tmin, tmax), if any.
template <class Shape>
std::optional<double> shoot(const Shape& shape, const Ray& r, double tmin = 0, double tmax = kInfinity) {
  double t;
  if (intersectShape(shape, r, tmin, tmax, t)) return t;
  return std::nullopt;
}

}  // namespace raygrid
