// The quad test in AVX doubles, compiled with -mavx for this file alone (src/raygrid/CMakeLists.txt)
// and called only where cpuHasAvx(). It includes nothing but the intrinsics and the lanes
// template: an inline function from a shared header compiled here for AVX could stand in for the
// baseline copy elsewhere.
#include <immintrin.h>

#include "raygrid/geometry/triangle_lanes.h"
#include "raygrid/geometry/triangle_quad.h"
#include "raygrid/geometry/triangle_rays.h"

namespace raygrid {

namespace {

// AVX's four lanes for intersectTriangleLanes, with the predicates of the SSE2 comparisons
// (ordered for <, >; unordered for !=, "not less", "not greater"), so that NaN lanes answer as
// they do there. No FMA: -mavx does not enable it, and -ffp-contract=off forbids contraction.
struct AvxLanes {
  static __m256d add(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
  static __m256d sub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
  static __m256d mul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
  static __m256d div(__m256d a, __m256d b) { return _mm256_div_pd(a, b); }
  static __m256d set1(double x) { return _mm256_set1_pd(x); }
  static __m256d load(const double* p) { return _mm256_loadu_pd(p); }
  static __m256d zero() { return _mm256_setzero_pd(); }
  static __m256d abs(__m256d a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
  static __m256d andMask(__m256d a, __m256d b) { return _mm256_and_pd(a, b); }
  static __m256d neq(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_NEQ_UQ); }
  static __m256d lt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LT_OS); }
  static __m256d gt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_GT_OS); }
  static __m256d nlt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_NLT_US); }
  static __m256d ngt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_NGT_US); }
  static int movemask(__m256d a) { return _mm256_movemask_pd(a); }
  static void store(double* p, __m256d a) { _mm256_storeu_pd(p, a); }
};

}  // namespace

int intersectTriangleQuadAvx(const TriangleQuad& q, const QuadRay& r, double tmax, double t[4], double u[4],
                             double v[4]) {
  return intersectTriangleLanes<AvxLanes>(
      _mm256_load_pd(q.e1[0]), _mm256_load_pd(q.e1[1]), _mm256_load_pd(q.e1[2]), _mm256_load_pd(q.e2[0]),
      _mm256_load_pd(q.e2[1]), _mm256_load_pd(q.e2[2]), _mm256_load_pd(q.p0[0]), _mm256_load_pd(q.p0[1]),
      _mm256_load_pd(q.p0[2]), _mm256_broadcast_sd(&r.origin[0]), _mm256_broadcast_sd(&r.origin[1]),
      _mm256_broadcast_sd(&r.origin[2]), _mm256_broadcast_sd(&r.dir[0]), _mm256_broadcast_sd(&r.dir[1]),
      _mm256_broadcast_sd(&r.dir[2]), _mm256_set1_pd(tmax), t, u, v);
}

int intersectTriangleRaysAvx(const double tri[9], const RayLanes8& rays, unsigned groups, const double tmax[8],
                             double t[8], double u[8], double v[8]) {
  return intersectTriangleRayLanes<AvxLanes, 4, __m256d>(tri, rays.o, rays.d, groups, tmax, t, u, v);
}

}  // namespace raygrid
