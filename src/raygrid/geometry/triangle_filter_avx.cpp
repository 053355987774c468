// The float filter in AVX, compiled with -mavx -ffp-contract=off for this file alone
// (src/raygrid/CMakeLists.txt) and called only where cpuHasAvx(). It includes nothing but the
// intrinsics and its own header, for the reason triangle_avx.cpp gives.
#include <immintrin.h>

#include "raygrid/geometry/triangle_filter.h"

namespace raygrid {

namespace {

// Row r of a (lanes 0–3) and b (lanes 4–7).
inline __m256 rows(const float* a, const float* b) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(a)), _mm_load_ps(b), 1);
}

}  // namespace

// Möller–Trumbore's numerators without the division, in float, against bounds on their error
// (docs/grid.md, "Float filter"): with s the determinant's sign, a lane is a proven miss when
// |det| exceeds its bound and u, v or t lies beyond its own bound outside [0, 1], [0, 1 − u] or
// (0, tmax). Every comparison is ordered, so a NaN lane (a triangle marked out of range) passes.
int filterTriangleQuadsAvx(const TriangleQuadFloat& a, const TriangleQuadFloat& b, const FilterRay& ray, double tmax) {
  const __m256 e1x = rows(a.e1[0], b.e1[0]), e1y = rows(a.e1[1], b.e1[1]), e1z = rows(a.e1[2], b.e1[2]);
  const __m256 e2x = rows(a.e2[0], b.e2[0]), e2y = rows(a.e2[1], b.e2[1]), e2z = rows(a.e2[2], b.e2[2]);
  const __m256 dx = _mm256_broadcast_ss(&ray.dir[0]), dy = _mm256_broadcast_ss(&ray.dir[1]),
               dz = _mm256_broadcast_ss(&ray.dir[2]);
  const __m256 px = _mm256_sub_ps(_mm256_mul_ps(dy, e2z), _mm256_mul_ps(dz, e2y));
  const __m256 py = _mm256_sub_ps(_mm256_mul_ps(dz, e2x), _mm256_mul_ps(dx, e2z));
  const __m256 pz = _mm256_sub_ps(_mm256_mul_ps(dx, e2y), _mm256_mul_ps(dy, e2x));
  const __m256 det =
      _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(e1x, px), _mm256_mul_ps(e1y, py)), _mm256_mul_ps(e1z, pz));
  const __m256 tx = _mm256_sub_ps(_mm256_broadcast_ss(&ray.origin[0]), rows(a.p0[0], b.p0[0]));
  const __m256 ty = _mm256_sub_ps(_mm256_broadcast_ss(&ray.origin[1]), rows(a.p0[1], b.p0[1]));
  const __m256 tz = _mm256_sub_ps(_mm256_broadcast_ss(&ray.origin[2]), rows(a.p0[2], b.p0[2]));
  const __m256 uu = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(tx, px), _mm256_mul_ps(ty, py)), _mm256_mul_ps(tz, pz));
  const __m256 qx = _mm256_sub_ps(_mm256_mul_ps(ty, e1z), _mm256_mul_ps(tz, e1y));
  const __m256 qy = _mm256_sub_ps(_mm256_mul_ps(tz, e1x), _mm256_mul_ps(tx, e1z));
  const __m256 qz = _mm256_sub_ps(_mm256_mul_ps(tx, e1y), _mm256_mul_ps(ty, e1x));
  const __m256 vv = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, qx), _mm256_mul_ps(dy, qy)), _mm256_mul_ps(dz, qz));
  const __m256 tt =
      _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(e2x, qx), _mm256_mul_ps(e2y, qy)), _mm256_mul_ps(e2z, qz));
  // The bounds: det 128u·D·E², the u and v numerators 128u·T·D·E, t's 128u·T·E², T = |o| + |p0|.
  const __m256 floor = _mm256_set1_ps(kFilterErrorFloor), c = _mm256_set1_ps(kFilterErrorScale);
  const __m256 errDir = _mm256_broadcast_ss(&ray.errDir);
  const __m256 edge = rows(a.edge, b.edge);
  const __m256 reach = _mm256_add_ps(_mm256_broadcast_ss(&ray.originReach), rows(a.reach, b.reach));
  const __m256 reachEdge = _mm256_mul_ps(reach, edge);
  const __m256 errDet = _mm256_add_ps(_mm256_mul_ps(errDir, _mm256_mul_ps(edge, edge)), floor);
  const __m256 errUv = _mm256_add_ps(_mm256_mul_ps(errDir, reachEdge), floor);
  const __m256 errT = _mm256_add_ps(_mm256_mul_ps(c, _mm256_mul_ps(reachEdge, edge)), floor);
  // The numerators times the determinant's sign, and |det| with a relative margin of 16 ulps for
  // the double test's division and the rounding of these sums.
  const __m256 signBit = _mm256_set1_ps(-0.0f);
  const __m256 s = _mm256_and_ps(det, signBit);
  const __m256 su = _mm256_xor_ps(uu, s), sv = _mm256_xor_ps(vv, s), st = _mm256_xor_ps(tt, s);
  const __m256 absDet = _mm256_andnot_ps(signBit, det);
  const __m256 detHi = _mm256_add_ps(_mm256_mul_ps(absDet, _mm256_set1_ps(1.0f + 0x1.0p-20f)), errDet);
  const __m256 negErrUv = _mm256_xor_ps(errUv, signBit);
  // A tmax below float's normal range, or past it, rejects nothing beyond it.
  const float tmaxF = tmax >= 0x1.0p-100 && tmax < 0x1.0p100 ? float(tmax) : __builtin_inff();
  const __m256 tHi = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(tmaxF), detHi), errT);
  __m256 miss = _mm256_cmp_ps(su, negErrUv, _CMP_LT_OQ);
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(sv, negErrUv, _CMP_LT_OQ));
  miss = _mm256_or_ps(
      miss, _mm256_cmp_ps(_mm256_add_ps(su, sv), _mm256_add_ps(detHi, _mm256_add_ps(errUv, errUv)), _CMP_GT_OQ));
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(st, _mm256_xor_ps(errT, signBit), _CMP_LT_OQ));
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(st, tHi, _CMP_GT_OQ));
  miss = _mm256_and_ps(miss, _mm256_cmp_ps(absDet, errDet, _CMP_GT_OQ));
  return ~_mm256_movemask_ps(miss) & 0xff;
}

}  // namespace raygrid
