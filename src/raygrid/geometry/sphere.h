// Sphere (or ellipsoid: a sphere under a linear map, or an open cone) intersected from its implicit
// equation. The quadratic is solved in the numerically careful form of Haines et al. (Ray Tracing Gems, ch. 7).
#pragma once

#include <cmath>

#include "raygrid/geometry/cone.h"
#include "raygrid/math/box.h"
#include "raygrid/math/ray.h"

namespace raygrid {

struct Sphere {
  Vec3 center;
  double radius = 1;
  bool ellipsoid = false;
  bool cone = false;  // an open cone: see setCone()
  // Ellipsoids: world = center + L · (unit point · radius); inv = L⁻¹ and L are both kept.
  double linear[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double inv[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

  // An open cone or cylinder (an NFF `c` read exactly) rides in the same slot: the grid, the World
  // and the Embree peer handle their second kind of primitive alike, and each function here
  // dispatches on `cone`. Its nine numbers are kept in inv's nine slots (an ellipsoid's, unused by a
  // cone): a Cone member beside them would make every Sphere larger and sphere scenes' rays slower
  // (docs/performance.md, "Levers tried"). center is then the cone's box centre and radius its
  // larger radius.
  void setCone(const Cone& c) {
    cone = true;
    ellipsoid = false;
    const double packed[9] = {c.base.x, c.base.y, c.base.z,     c.axis.x,    c.axis.y,
                              c.axis.z, c.height, c.baseRadius, c.apexRadius};
    for (int i = 0; i < 9; ++i) inv[i / 3][i % 3] = packed[i];
    center = c.bounds().center();
    radius = c.maxRadius();
  }
  Cone coneSide() const {
    return {{inv[0][0], inv[0][1], inv[0][2]}, {inv[1][0], inv[1][1], inv[1][2]}, inv[2][0], inv[2][1], inv[2][2]};
  }

  static Vec3 apply(const double m[3][3], const Vec3& v) {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  static Vec3 applyTransposed(const double m[3][3], const Vec3& v) {
    return {m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z, m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
            m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z};
  }

  Box bounds() const {
    if (cone) return coneSide().bounds();
    Box b;
    if (!ellipsoid) {
      b.extend(center - Vec3(radius));
      b.extend(center + Vec3(radius));
      return b;
    }
    // Exact box of an ellipsoid: half-extent along axis i is radius · |row i of L|.
    Vec3 h;
    for (int i = 0; i < 3; ++i)
      h[i] =
          radius * std::sqrt(linear[i][0] * linear[i][0] + linear[i][1] * linear[i][1] + linear[i][2] * linear[i][2]);
    b.extend(center - h);
    b.extend(center + h);
    return b;
  }

  // Outward unit normal at a world point on the surface.
  Vec3 normalAt(const Vec3& p) const {
    if (cone) return coneSide().normalAt(p);
    if (!ellipsoid) return normalize(p - center);
    const Vec3 local = apply(inv, p - center);
    return normalize(applyTransposed(inv, local));
  }

  // The point pulled back onto the surface: removes the error of origin + t·dir.
  Vec3 project(const Vec3& p) const {
    if (cone) return coneSide().project(p);
    if (!ellipsoid) return center + normalize(p - center) * radius;
    const Vec3 local = apply(inv, p - center);
    return center + apply(linear, normalize(local) * radius);
  }
};

// A cone's test out of line: inlined into every sphere test, it costs sphere scenes instructions
// in the grid's loops though no sphere takes it (docs/performance.md, "Levers tried").
[[gnu::noinline]] inline bool intersectConeOf(const Sphere& s, const Ray& r, double tmin, double tmax, double& t) {
  return intersectCone(s.coneSide(), r, tmin, tmax, t);
}

// Nearest root in (tmin, tmax). Works for non-unit directions; t is in the ray's own parameter.
[[nodiscard]] inline bool intersectSphere(const Sphere& s, const Ray& r, double tmin, double tmax, double& t) {
  if (s.cone) [[unlikely]]
    return intersectConeOf(s, r, tmin, tmax, t);
  Vec3 o = r.origin - s.center;
  Vec3 d = r.dir;
  if (s.ellipsoid) {
    o = Sphere::apply(s.inv, o);
    d = Sphere::apply(s.inv, d);
  }
  const double a = dot(d, d);
  if (a == 0) return false;
  const double b = dot(o, d);  // half of the usual b
  // Discriminant from the perpendicular distance, avoiding cancellation for distant spheres.
  const Vec3 perp = o - d * (b / a);
  const double disc = s.radius * s.radius - dot(perp, perp);
  if (disc < 0) return false;
  const double c = dot(o, o) - s.radius * s.radius;
  const double q = -b - std::copysign(std::sqrt(a * disc), b);
  double t0 = c / q, t1 = q / a;
  if (q == 0) t0 = t1 = 0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > tmin && t0 < tmax) {
    t = t0;
    return true;
  }
  if (t1 > tmin && t1 < tmax) {
    t = t1;
    return true;
  }
  return false;
}

}  // namespace raygrid
