// Conservative primitive–cell overlap tests used to bin triangles and spheres into grid cells.
// A false "overlaps" costs a wasted test; a false "misses" loses hits, so every test errs wide.
#pragma once

#include <algorithm>
#include <cmath>

#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/triangle.h"
#include "raygrid/math/box.h"

namespace raygrid {

// Separating-axis test of a triangle against an axis-aligned box given by its centre and
// half-size (Akenine-Möller's formulation: the box's three face normals, the triangle's normal
// and the nine edge × axis cross products). The box axes are assumed already checked by the
// caller, which only visits cells overlapping the triangle's bounding box. Degenerate triangles
// (a segment, a point) have zero normal and zero cross products for their parallel axes; those
// axes then separate nothing, and the remaining ones are still valid separating axes.
inline bool triangleOverlapsBoxSat(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& centre,
                                   const Vec3& half) {
  const Vec3 v0 = a - centre, v1 = b - centre, v2 = c - centre;
  const Vec3 f[3] = {v1 - v0, v2 - v1, v0 - v2};
  // The triangle's plane against the box: the box's projected radius on n against n·v0.
  const Vec3 n = cross(f[0], f[1]);
  const double planeRadius = half.x * std::abs(n.x) + half.y * std::abs(n.y) + half.z * std::abs(n.z);
  if (std::abs(dot(n, v0)) > planeRadius) return false;
  for (int e = 0; e < 3; ++e) {
    const Vec3& fe = f[e];
    // axis = unit(x) × fe = (0, -fe.z, fe.y); and likewise for y and z, written out.
    const Vec3 axes[3] = {{0, -fe.z, fe.y}, {fe.z, 0, -fe.x}, {-fe.y, fe.x, 0}};
    for (const Vec3& ax : axes) {
      const double p0 = dot(ax, v0), p1 = dot(ax, v1), p2 = dot(ax, v2);
      const double r = half.x * std::abs(ax.x) + half.y * std::abs(ax.y) + half.z * std::abs(ax.z);
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  return true;
}

// Sphere against a box: the squared distance from the centre to the box against the radius.
inline bool sphereOverlapsBox(const Vec3& centre, double radius, const Box& box) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({box.lo[a] - centre[a], 0.0, centre[a] - box.hi[a]});
    d2 += d * d;
  }
  return d2 <= radius * radius;
}

// Radius of a sphere that surely contains the ellipsoid: radius times the Frobenius norm of
// the linear part, an upper bound of its largest singular value.
inline double boundingRadius(const Sphere& s) {
  if (!s.ellipsoid) return s.radius;
  double f = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f += s.linear[i][j] * s.linear[i][j];
  return s.radius * std::sqrt(f);
}

}  // namespace raygrid
