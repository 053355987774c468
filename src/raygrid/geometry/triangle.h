// Triangle stored for the Möller–Trumbore test: one vertex and two edges, precomputed.
// The test gives t and the barycentrics (u, v) of vertices 1 and 2 used for interpolation.
#pragma once

#include <cmath>

#include "raygrid/math/box.h"
#include "raygrid/math/ray.h"

namespace raygrid {

struct Triangle {
  Vec3 p0, e1, e2;  // p1 = p0 + e1, p2 = p0 + e2

  static Triangle fromVertices(const Vec3& a, const Vec3& b, const Vec3& c) { return {a, b - a, c - a}; }
  Vec3 vertex(int i) const { return i == 0 ? p0 : (i == 1 ? p0 + e1 : p0 + e2); }
  Vec3 faceNormal() const { return normalize(cross(e1, e2)); }
  Box bounds() const {
    Box b;
    b.extend(p0);
    b.extend(p0 + e1);
    b.extend(p0 + e2);
    return b;
  }
};

// Möller & Trumbore 1997. Accepts hits with tmin < t < tmax. No epsilon on the determinant:
// degenerate (zero-area) triangles and rays in the triangle's plane give det == 0 and miss.
// Edges are inclusive so that a ray through a shared edge hits one of the two triangles.
[[nodiscard]] inline bool intersectTriangle(const Triangle& tri, const Ray& r, double tmin, double tmax, double& t,
                                            double& u, double& v) {
  const Vec3 pvec = cross(r.dir, tri.e2);
  const double det = dot(tri.e1, pvec);
  if (det == 0 || !std::isfinite(det)) return false;
  const double invDet = 1.0 / det;
  const Vec3 tvec = r.origin - tri.p0;
  u = dot(tvec, pvec) * invDet;
  if (u < 0 || u > 1) return false;
  const Vec3 qvec = cross(tvec, tri.e1);
  v = dot(r.dir, qvec) * invDet;
  if (v < 0 || u + v > 1) return false;
  t = dot(tri.e2, qvec) * invDet;
  return t > tmin && t < tmax;
}

}  // namespace raygrid
