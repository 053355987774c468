// Compiled for AVX-512 (src/raygrid/CMakeLists.txt), called only where sphereLanesAvailable().
#include "raygrid/geometry/sphere_lanes.h"

#ifdef __AVX512F__
#include <immintrin.h>

#include "raygrid/geometry/sphere_disc_lanes.h"
#endif

namespace raygrid {

#ifdef __AVX512F__

bool sphereLanesAvailable() {
  // libgcc's check covers the operating system's saving of the AVX-512 registers (XCR0) too.
  static const bool on = [] {
    __builtin_cpu_init();
    return bool(__builtin_cpu_supports("avx512f"));
  }();
  return on;
}

namespace {

// AVX-512's eight lanes for roundSphereMayHitLanes.
struct Lanes {
  static __m512d add(__m512d a, __m512d b) { return _mm512_add_pd(a, b); }
  static __m512d sub(__m512d a, __m512d b) { return _mm512_sub_pd(a, b); }
  static __m512d mul(__m512d a, __m512d b) { return _mm512_mul_pd(a, b); }
  static __m512d div(__m512d a, __m512d b) { return _mm512_div_pd(a, b); }
  static __m512d set1(double x) { return _mm512_set1_pd(x); }
  static __m512d zero() { return _mm512_setzero_pd(); }
  static __mmask8 nlt(__m512d a, __m512d b) { return _mm512_cmp_pd_mask(a, b, _CMP_NLT_US); }
};

unsigned mayHit8(const double (&c)[3], double radius, const RayLanes& rays, int first) {
  return roundSphereMayHitLanes<Lanes>(_mm512_loadu_pd(&rays.o[0][first]), _mm512_loadu_pd(&rays.o[1][first]),
                                       _mm512_loadu_pd(&rays.o[2][first]), _mm512_loadu_pd(&rays.d[0][first]),
                                       _mm512_loadu_pd(&rays.d[1][first]), _mm512_loadu_pd(&rays.d[2][first]), c[0],
                                       c[1], c[2], radius);
}

}  // namespace

unsigned roundSphereMayHit(double cx, double cy, double cz, double radius, const RayLanes& rays, unsigned todo) {
  if (!sphereLanesAvailable()) return todo;
  const double centre[3] = {cx, cy, cz};
  unsigned keep = 0;
  if (todo & 0xffu) keep |= mayHit8(centre, radius, rays, 0);
  if (todo >> 8) keep |= mayHit8(centre, radius, rays, 8) << 8;
  return keep & todo;
}

#else  // not built for AVX-512 (another processor family): every ray goes to the exact test

bool sphereLanesAvailable() { return false; }
unsigned roundSphereMayHit(double, double, double, double, const RayLanes&, unsigned todo) { return todo; }

#endif

}  // namespace raygrid
