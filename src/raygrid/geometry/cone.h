// Open cone, frustum or cylinder: the side surface between two rims on a common axis, no caps.
// Intersected exactly in double from the implicit equation |q⊥|² = (r0 + k·z)², k the slope.
#pragma once

#include <algorithm>
#include <cmath>

#include "raygrid/math/box.h"
#include "raygrid/math/ray.h"

namespace raygrid {

struct Cone {
  Vec3 base;              // centre of the base rim
  Vec3 axis{0, 1, 0};     // unit vector from the base rim's centre to the apex rim's centre
  double height = 1;      // distance between the two rim centres, > 0
  double baseRadius = 1;  // radius at the base rim, >= 0
  double apexRadius = 1;  // radius at the apex rim, >= 0 (equal radii: a cylinder; 0: a pointed cone)

  // From the NFF description: base centre and radius, apex centre and radius. The caller has
  // rejected equal centres and negative radii.
  static Cone fromEnds(const Vec3& base, double baseRadius, const Vec3& apex, double apexRadius) {
    const Vec3 d = apex - base;
    const double h = length(d);
    return {base, d / h, h, baseRadius, apexRadius};
  }

  double maxRadius() const { return std::max(baseRadius, apexRadius); }

  // Exact box of the side surface: the union of the rims' boxes. A rim of radius r around c with
  // unit normal a spans c_i ± r·sqrt(1 − a_i²) along axis i; sqrt(a_j² + a_k²) is the same value
  // without the cancellation of 1 − a_i² for an axis nearly along i.
  Box bounds() const {
    const Vec3 a2 = axis * axis;
    const Vec3 s{std::sqrt(a2.y + a2.z), std::sqrt(a2.x + a2.z), std::sqrt(a2.x + a2.y)};
    const Vec3 apex = base + axis * height;
    Box b;
    b.extend(base - s * baseRadius);
    b.extend(base + s * baseRadius);
    b.extend(apex - s * apexRadius);
    b.extend(apex + s * apexRadius);
    return b;
  }

  // Outward unit normal: the gradient of |q⊥| − (r0 + k·z), which tilts towards the apex of a
  // narrowing cone. On the axis (a pointed apex) it is undefined; a finite unit vector is given.
  Vec3 normalAt(const Vec3& p) const {
    const double k = (apexRadius - baseRadius) / height;
    const Vec3 q = p - base;
    const Vec3 qp = q - axis * dot(q, axis);
    const double len = length(qp);
    if (len > 0) return normalize(qp / len - axis * k);
    if (k != 0) return k < 0 ? axis : -axis;
    // Some perpendicular: crossing with a basis vector at least 60° from the axis stays well-scaled.
    return normalize(cross(axis, std::abs(axis.x) < 0.5 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
  }

  // The point pulled back onto the surface radially at the same z: removes the error of
  // origin + t·dir. A point on the axis has no radial direction and is returned unchanged.
  Vec3 project(const Vec3& p) const {
    const double k = (apexRadius - baseRadius) / height;
    const Vec3 q = p - base;
    const double z = dot(q, axis);
    const Vec3 qp = q - axis * z;
    const double len = length(qp);
    if (!(len > 0)) return p;
    return base + axis * z + qp * ((baseRadius + k * z) / len);
  }
};

// Nearest hit of the open side surface with tmin < t < tmax. Works for non-unit directions; t is
// in the ray's own parameter. Both roots are candidates: a ray can enter through an open end and
// hit the inside wall. Restricting z to [0, height] also rejects the infinite cone's other nappe,
// since r0 + k·z lies between the two (non-negative) radii there.
[[nodiscard]] inline bool intersectCone(const Cone& c, const Ray& r, double tmin, double tmax, double& t) {
  const double dd = dot(r.dir, r.dir);
  if (!(dd > 0)) return false;
  // Solve from the ray's point nearest the cone's middle (parameter t0): from a distant origin
  // the coefficients would be huge and cancel in the discriminant, as in sphere.h.
  const Vec3 mid = c.base + c.axis * (0.5 * c.height);
  const double t0 = dot(mid - r.origin, r.dir) / dd;
  const Vec3 q = r.origin + r.dir * t0 - c.base;
  const double k = (c.apexRadius - c.baseRadius) / c.height;
  const double zq = dot(q, c.axis), zd = dot(r.dir, c.axis);
  const Vec3 qp = q - c.axis * zq, dp = r.dir - c.axis * zd;
  const double rq = c.baseRadius + k * zq, rd = k * zd;
  // |qp + dp·s|² − (rq + rd·s)² = a·s² + 2b·s + cc, s = t − t0.
  const double a = dot(dp, dp) - rd * rd;
  const double b = dot(qp, dp) - rq * rd;
  const double cc = dot(qp, qp) - rq * rq;
  // Also catches NaN or infinite input: it reaches a or b.
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(cc)) return false;
  double s[2];
  int n = 0;
  if (a == 0) {
    // Parallel to a generator line: one root. Parallel to a cylinder's axis: b == 0 as well, and
    // the ray misses unless it lies in the wall, which counts as a miss.
    if (b == 0) return false;
    s[n++] = -cc / (2 * b);
  } else {
    const double disc = b * b - a * cc;
    if (disc < 0) return false;
    const double h = -b - std::copysign(std::sqrt(disc), b);
    s[0] = h == 0 ? 0 : cc / h;
    s[1] = h / a;
    if (s[0] > s[1]) std::swap(s[0], s[1]);
    n = 2;
  }
  for (int i = 0; i < n; ++i) {
    const double ti = t0 + s[i];
    const double z = zq + zd * s[i];
    if (ti > tmin && ti < tmax && z >= 0 && z <= c.height) {
      t = ti;
      return true;
    }
  }
  return false;
}

// Conservative overlap with an axis-aligned box, for the grid's cell assignment: false only when
// the box surely holds no point of the side surface. Any point of the box lies within half its
// diagonal of its centre, so the box is rejected when the centre is farther than that from the
// surface. The nearest surface point lies in the centre's meridian half-plane, which makes that
// distance exact: the 2-D distance from (z, |q⊥|) to the generator segment (0, r0)–(h, r1).
[[nodiscard]] inline bool coneMayOverlapBox(const Cone& c, const Box& box) {
  const Vec3 centre = box.center();
  const double halfDiagonal = 0.5 * length(box.size());
  // Room for rounding, far above the few ulps of the magnitudes involved.
  const double slack =
      1e-12 * (maxComponent(vabs(centre)) + maxComponent(vabs(c.base)) + halfDiagonal + c.height + c.maxRadius());
  Box grown = c.bounds();
  grown.lo -= Vec3(slack);
  grown.hi += Vec3(slack);
  if (!grown.overlaps(box)) return false;
  const Vec3 q = centre - c.base;
  const double z = dot(q, c.axis);
  const double rho = length(q - c.axis * z);
  const double gz = c.height, gr = c.apexRadius - c.baseRadius;
  const double u = std::clamp((z * gz + (rho - c.baseRadius) * gr) / (gz * gz + gr * gr), 0.0, 1.0);
  const double dz = z - u * gz, dr = rho - c.baseRadius - u * gr;
  // Written so that NaN (an unbounded box) keeps the box.
  return !(std::sqrt(dz * dz + dr * dr) > halfDiagonal + slack);
}

}  // namespace raygrid
