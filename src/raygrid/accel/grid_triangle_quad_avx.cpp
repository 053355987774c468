// The quad test in AVX doubles, compiled with -mavx for this file alone (src/raygrid/CMakeLists.txt)
// and called only where cpuHasAvx(). It includes nothing but the intrinsics: an inline function
// from a shared header compiled here for AVX could stand in for the baseline copy elsewhere.
#include <immintrin.h>

#include "raygrid/accel/grid_triangle_quad.h"

namespace raygrid {

// The same operations in the same order as intersectTriangleLanes (grid_triangle_pair.h), four
// lanes wide; the comparisons use the predicates of the SSE2 forms there (ordered for <, >;
// unordered for !=, "not less", "not greater"), so NaN lanes answer as they do. No FMA: -mavx
// does not enable it, and -ffp-contract=off forbids contraction besides.
int intersectTriangleQuadAvx(const TriangleQuad& q, const QuadRay& r, double tmax, double t[4], double u[4],
                             double v[4]) {
  const __m256d ox = _mm256_broadcast_sd(&r.origin[0]), oy = _mm256_broadcast_sd(&r.origin[1]),
                oz = _mm256_broadcast_sd(&r.origin[2]);
  const __m256d dx = _mm256_broadcast_sd(&r.dir[0]), dy = _mm256_broadcast_sd(&r.dir[1]),
                dz = _mm256_broadcast_sd(&r.dir[2]);
  const __m256d e1x = _mm256_load_pd(q.e1[0]), e1y = _mm256_load_pd(q.e1[1]), e1z = _mm256_load_pd(q.e1[2]);
  const __m256d e2x = _mm256_load_pd(q.e2[0]), e2y = _mm256_load_pd(q.e2[1]), e2z = _mm256_load_pd(q.e2[2]);
  const __m256d p0x = _mm256_load_pd(q.p0[0]), p0y = _mm256_load_pd(q.p0[1]), p0z = _mm256_load_pd(q.p0[2]);
  const __m256d px = _mm256_sub_pd(_mm256_mul_pd(dy, e2z), _mm256_mul_pd(dz, e2y));
  const __m256d py = _mm256_sub_pd(_mm256_mul_pd(dz, e2x), _mm256_mul_pd(dx, e2z));
  const __m256d pz = _mm256_sub_pd(_mm256_mul_pd(dx, e2y), _mm256_mul_pd(dy, e2x));
  const __m256d det =
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(e1x, px), _mm256_mul_pd(e1y, py)), _mm256_mul_pd(e1z, pz));
  const __m256d invDet = _mm256_div_pd(_mm256_set1_pd(1.0), det);
  const __m256d tx = _mm256_sub_pd(ox, p0x), ty = _mm256_sub_pd(oy, p0y), tz = _mm256_sub_pd(oz, p0z);
  const __m256d uu = _mm256_mul_pd(
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(tx, px), _mm256_mul_pd(ty, py)), _mm256_mul_pd(tz, pz)), invDet);
  const __m256d qx = _mm256_sub_pd(_mm256_mul_pd(ty, e1z), _mm256_mul_pd(tz, e1y));
  const __m256d qy = _mm256_sub_pd(_mm256_mul_pd(tz, e1x), _mm256_mul_pd(tx, e1z));
  const __m256d qz = _mm256_sub_pd(_mm256_mul_pd(tx, e1y), _mm256_mul_pd(ty, e1x));
  const __m256d vv = _mm256_mul_pd(
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, qx), _mm256_mul_pd(dy, qy)), _mm256_mul_pd(dz, qz)), invDet);
  const __m256d tt = _mm256_mul_pd(
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(e2x, qx), _mm256_mul_pd(e2y, qy)), _mm256_mul_pd(e2z, qz)), invDet);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d absDet = _mm256_andnot_pd(_mm256_set1_pd(-0.0), det);
  __m256d ok = _mm256_and_pd(_mm256_cmp_pd(det, zero, _CMP_NEQ_UQ),
                             _mm256_cmp_pd(absDet, _mm256_set1_pd(__builtin_inf()), _CMP_LT_OS));
  ok = _mm256_and_pd(ok, _mm256_and_pd(_mm256_cmp_pd(uu, zero, _CMP_NLT_US), _mm256_cmp_pd(uu, one, _CMP_NGT_US)));
  ok = _mm256_and_pd(ok, _mm256_and_pd(_mm256_cmp_pd(vv, zero, _CMP_NLT_US),
                                       _mm256_cmp_pd(_mm256_add_pd(uu, vv), one, _CMP_NGT_US)));
  ok = _mm256_and_pd(ok, _mm256_and_pd(_mm256_cmp_pd(tt, zero, _CMP_GT_OS),
                                       _mm256_cmp_pd(tt, _mm256_set1_pd(tmax), _CMP_LT_OS)));
  const int mask = _mm256_movemask_pd(ok);
  if (mask) {
    _mm256_storeu_pd(t, tt);
    _mm256_storeu_pd(u, uu);
    _mm256_storeu_pd(v, vv);
  }
  return mask;
}

}  // namespace raygrid
