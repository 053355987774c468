// Two Möller–Trumbore triangle tests at once in SSE2 doubles, bit for bit the answers of
// intersectTriangle (geometry/triangle.h): the grid's cells test their triangles in pairs.
#pragma once

#include <emmintrin.h>

#include "raygrid/geometry/triangle.h"

namespace raygrid {

// The ray broadcast into both lanes once per ray, not once per pair.
struct PairRay {
  __m128d ox, oy, oz, dx, dy, dz;
  explicit PairRay(const Ray& r)
      : ox(_mm_set1_pd(r.origin.x)),
        oy(_mm_set1_pd(r.origin.y)),
        oz(_mm_set1_pd(r.origin.z)),
        dx(_mm_set1_pd(r.dir.x)),
        dy(_mm_set1_pd(r.dir.y)),
        dz(_mm_set1_pd(r.dir.z)) {}
};

// The test of two triangles given lane by lane (edge 1, edge 2, vertex 0 per axis): returns a bit
// mask (1: lane 0, 2: lane 1) of the hits with t in (0, tmax) and, when any, their t, u, v. Every
// value is computed with the same operations in the same order as intersectTriangle (IEEE double
// arithmetic is the same in a vector lane as in a scalar register, and C++ without -ffast-math
// contracts nothing), and a lane hits exactly when the scalar test would return true. What it
// saves is the scalar test's early exits: their branches are unpredictable in a grid cell, where
// a ray misses most triangles it meets.
inline int intersectTriangleLanes(__m128d e1x, __m128d e1y, __m128d e1z, __m128d e2x, __m128d e2y, __m128d e2z,
                                  __m128d p0x, __m128d p0y, __m128d p0z, const PairRay& r, double tmax, double t[2],
                                  double u[2], double v[2]) {
  // pvec = cross(dir, e2), as Vec3's cross writes it.
  const __m128d px = _mm_sub_pd(_mm_mul_pd(r.dy, e2z), _mm_mul_pd(r.dz, e2y));
  const __m128d py = _mm_sub_pd(_mm_mul_pd(r.dz, e2x), _mm_mul_pd(r.dx, e2z));
  const __m128d pz = _mm_sub_pd(_mm_mul_pd(r.dx, e2y), _mm_mul_pd(r.dy, e2x));
  // dot(a, b) = (a.x b.x + a.y b.y) + a.z b.z, left to right.
  const __m128d det = _mm_add_pd(_mm_add_pd(_mm_mul_pd(e1x, px), _mm_mul_pd(e1y, py)), _mm_mul_pd(e1z, pz));
  const __m128d invDet = _mm_div_pd(_mm_set1_pd(1.0), det);
  const __m128d tx = _mm_sub_pd(r.ox, p0x), ty = _mm_sub_pd(r.oy, p0y), tz = _mm_sub_pd(r.oz, p0z);
  const __m128d uu =
      _mm_mul_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(tx, px), _mm_mul_pd(ty, py)), _mm_mul_pd(tz, pz)), invDet);
  // qvec = cross(tvec, e1).
  const __m128d qx = _mm_sub_pd(_mm_mul_pd(ty, e1z), _mm_mul_pd(tz, e1y));
  const __m128d qy = _mm_sub_pd(_mm_mul_pd(tz, e1x), _mm_mul_pd(tx, e1z));
  const __m128d qz = _mm_sub_pd(_mm_mul_pd(tx, e1y), _mm_mul_pd(ty, e1x));
  const __m128d vv =
      _mm_mul_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(r.dx, qx), _mm_mul_pd(r.dy, qy)), _mm_mul_pd(r.dz, qz)), invDet);
  const __m128d tt =
      _mm_mul_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(e2x, qx), _mm_mul_pd(e2y, qy)), _mm_mul_pd(e2z, qz)), invDet);
  const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
  // The scalar test's conditions: det != 0 and finite; !(u < 0 || u > 1); !(v < 0 || u + v > 1);
  // 0 < t < tmax. The "not less" forms keep NaN behaving as in the scalar code.
  const __m128d absDet = _mm_andnot_pd(_mm_set1_pd(-0.0), det);
  __m128d ok = _mm_and_pd(_mm_cmpneq_pd(det, zero), _mm_cmplt_pd(absDet, _mm_set1_pd(kInfinity)));
  ok = _mm_and_pd(ok, _mm_and_pd(_mm_cmpnlt_pd(uu, zero), _mm_cmpngt_pd(uu, one)));
  ok = _mm_and_pd(ok, _mm_and_pd(_mm_cmpnlt_pd(vv, zero), _mm_cmpngt_pd(_mm_add_pd(uu, vv), one)));
  ok = _mm_and_pd(ok, _mm_and_pd(_mm_cmpgt_pd(tt, zero), _mm_cmplt_pd(tt, _mm_set1_pd(tmax))));
  const int mask = _mm_movemask_pd(ok);
  if (mask) {
    _mm_storeu_pd(t, tt);
    _mm_storeu_pd(u, uu);
    _mm_storeu_pd(v, vv);
  }
  return mask;
}

// Tests a and b against the ray with t in (0, tmax): intersectTriangleLanes with a in lane 0.
inline int intersectTrianglePair(const Triangle& a, const Triangle& b, const PairRay& r, double tmax, double t[2],
                                 double u[2], double v[2]) {
  return intersectTriangleLanes(_mm_set_pd(b.e1.x, a.e1.x), _mm_set_pd(b.e1.y, a.e1.y), _mm_set_pd(b.e1.z, a.e1.z),
                                _mm_set_pd(b.e2.x, a.e2.x), _mm_set_pd(b.e2.y, a.e2.y), _mm_set_pd(b.e2.z, a.e2.z),
                                _mm_set_pd(b.p0.x, a.p0.x), _mm_set_pd(b.p0.y, a.p0.y), _mm_set_pd(b.p0.z, a.p0.z), r,
                                tmax, t, u, v);
}

}  // namespace raygrid
