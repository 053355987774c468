// Two Möller–Trumbore triangle tests at once in SSE2 doubles, bit for bit the answers of
// intersectTriangle (geometry/triangle.h): the grid's leaves test their triangles in pairs.
#pragma once

#include <emmintrin.h>

#include "raygrid/geometry/triangle.h"
#include "raygrid/geometry/triangle_lanes.h"
#include "raygrid/geometry/triangle_rays.h"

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

// SSE2's two lanes for intersectTriangleLanes (triangle_lanes.h).
struct Sse2Lanes {
  static __m128d add(__m128d a, __m128d b) { return _mm_add_pd(a, b); }
  static __m128d sub(__m128d a, __m128d b) { return _mm_sub_pd(a, b); }
  static __m128d mul(__m128d a, __m128d b) { return _mm_mul_pd(a, b); }
  static __m128d div(__m128d a, __m128d b) { return _mm_div_pd(a, b); }
  static __m128d set1(double x) { return _mm_set1_pd(x); }
  static __m128d load(const double* p) { return _mm_loadu_pd(p); }
  static __m128d zero() { return _mm_setzero_pd(); }
  static __m128d abs(__m128d a) { return _mm_andnot_pd(_mm_set1_pd(-0.0), a); }
  static __m128d andMask(__m128d a, __m128d b) { return _mm_and_pd(a, b); }
  static __m128d neq(__m128d a, __m128d b) { return _mm_cmpneq_pd(a, b); }
  static __m128d lt(__m128d a, __m128d b) { return _mm_cmplt_pd(a, b); }
  static __m128d gt(__m128d a, __m128d b) { return _mm_cmpgt_pd(a, b); }
  static __m128d nlt(__m128d a, __m128d b) { return _mm_cmpnlt_pd(a, b); }
  static __m128d ngt(__m128d a, __m128d b) { return _mm_cmpngt_pd(a, b); }
  static int movemask(__m128d a) { return _mm_movemask_pd(a); }
  static void store(double* p, __m128d a) { _mm_storeu_pd(p, a); }
};

// Tests a and b against the ray with t in (0, tmax): a bit mask (1: a, 2: b) of the hits and
// their t, u, v, bit for bit intersectTriangle's (triangle_lanes.h).
inline int intersectTrianglePair(const Triangle& a, const Triangle& b, const PairRay& r, double tmax, double t[2],
                                 double u[2], double v[2]) {
  return intersectTriangleLanes<Sse2Lanes>(
      _mm_set_pd(b.e1.x, a.e1.x), _mm_set_pd(b.e1.y, a.e1.y), _mm_set_pd(b.e1.z, a.e1.z), _mm_set_pd(b.e2.x, a.e2.x),
      _mm_set_pd(b.e2.y, a.e2.y), _mm_set_pd(b.e2.z, a.e2.z), _mm_set_pd(b.p0.x, a.p0.x), _mm_set_pd(b.p0.y, a.p0.y),
      _mm_set_pd(b.p0.z, a.p0.z), r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, _mm_set1_pd(tmax), t, u, v);
}

// intersectTriangleRaysAvx's SSE2 form: groups of two rays (bit g: rays 2g and 2g + 1).
inline int intersectTriangleRaysSse2(const Triangle& tri, const RayLanes8& rays, unsigned groups, const double tmax[8],
                                     double t[8], double u[8], double v[8]) {
  return intersectTriangleRayLanes<Sse2Lanes, 2, __m128d>(&tri.p0.x, rays.o, rays.d, groups, tmax, t, u, v);
}

}  // namespace raygrid
