// Compiled for AVX-512 (src/raygrid/CMakeLists.txt), called only where shapeLanesAvailable().
#include "raygrid/geometry/shape_lanes.h"

#ifdef __AVX512F__
// GCC 12's AVX-512 headers start some intrinsics from a deliberately undefined register
// (_mm512_undefined_pd), which -Wmaybe-uninitialized reports at every use.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include <cstdint>

#include "raygrid/geometry/sphere_disc_lanes.h"
#endif

namespace raygrid {

#ifdef __AVX512F__

bool shapeLanesAvailable() {
  // libgcc's check covers the operating system's saving of the AVX-512 registers (XCR0) too.
  static const bool on = [] {
    __builtin_cpu_init();
    return bool(__builtin_cpu_supports("avx512f"));
  }();
  return on;
}

namespace {

using V = __m512d;

// AVX-512's eight lanes for roundSphereHitLanes: comparisons give masks, with SSE2's predicates
// (ordered for <, >, ==; unordered for != and "not less").
struct Lanes {
  static V add(V a, V b) { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm512_mul_pd(a, b); }
  static V div(V a, V b) { return _mm512_div_pd(a, b); }
  static V sqrt(V a) { return _mm512_sqrt_pd(a); }
  static V neg(V a) { return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), sign())); }
  static V copySign(V magnitude, V s) {
    const __m512i m = _mm512_castpd_si512(magnitude), from = _mm512_castpd_si512(s);
    return _mm512_castsi512_pd(_mm512_or_si512(_mm512_and_si512(from, sign()), _mm512_andnot_si512(sign(), m)));
  }
  static V set1(double x) { return _mm512_set1_pd(x); }
  static V zero() { return _mm512_setzero_pd(); }
  static V select(__mmask8 m, V a, V b) { return _mm512_mask_blend_pd(m, b, a); }
  static __mmask8 andMask(__mmask8 a, __mmask8 b) { return __mmask8(a & b); }
  static __mmask8 orMask(__mmask8 a, __mmask8 b) { return __mmask8(a | b); }
  static __mmask8 neq(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_NEQ_UQ); }
  static __mmask8 nlt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_NLT_US); }
  static __mmask8 eq(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }
  static __mmask8 lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static __mmask8 gt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }

 private:
  static __m512i sign() { return _mm512_set1_epi64(std::int64_t(0x8000000000000000ull)); }
};

V at(const double* lanes, int first) { return _mm512_load_pd(lanes + first); }

// The two halves of a packet: lanes 0–7 and 8–15, each only where todo has a ray.
template <class Half>
unsigned inHalves(unsigned todo, Half&& half) {
  unsigned out = 0;
  if (todo & 0xffu) out |= half(0);
  if (todo >> 8) out |= half(8) << 8;
  return out & todo;
}

}  // namespace

unsigned roundSphereHits(double cx, double cy, double cz, double radius, const RayLanes& rays, unsigned todo) {
  return inHalves(todo, [&](int k) {
    V t;
    return unsigned(roundSphereHitLanes<Lanes>(at(rays.o[0], k), at(rays.o[1], k), at(rays.o[2], k), at(rays.d[0], k),
                                               at(rays.d[1], k), at(rays.d[2], k), cx, cy, cz, radius, at(rays.tmax, k),
                                               t));
  });
}

unsigned planeHits(double px, double py, double pz, double nx, double ny, double nz, const RayLanes& rays,
                   unsigned todo) {
  const V x = _mm512_set1_pd(nx), y = _mm512_set1_pd(ny), z = _mm512_set1_pd(nz);
  return inHalves(todo, [&](int k) {
    // denom = dot(dir, n); t = dot(p - origin, n) / denom; a hit where denom != 0 and 0 < t < tmax,
    // each comparison false on NaN as the scalar one is.
    const V denom = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(at(rays.d[0], k), x), _mm512_mul_pd(at(rays.d[1], k), y)),
                                  _mm512_mul_pd(at(rays.d[2], k), z));
    const V ox = _mm512_sub_pd(_mm512_set1_pd(px), at(rays.o[0], k));
    const V oy = _mm512_sub_pd(_mm512_set1_pd(py), at(rays.o[1], k));
    const V oz = _mm512_sub_pd(_mm512_set1_pd(pz), at(rays.o[2], k));
    const V num = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(ox, x), _mm512_mul_pd(oy, y)), _mm512_mul_pd(oz, z));
    const V t = _mm512_div_pd(num, denom);
    const __mmask8 hit = _mm512_cmp_pd_mask(denom, _mm512_setzero_pd(), _CMP_NEQ_UQ) &
                         _mm512_cmp_pd_mask(t, _mm512_setzero_pd(), _CMP_GT_OQ) &
                         _mm512_cmp_pd_mask(t, at(rays.tmax, k), _CMP_LT_OQ);
    return unsigned(hit);
  });
}

#else  // not built for AVX-512 (another processor family): never called

bool shapeLanesAvailable() { return false; }
unsigned roundSphereHits(double, double, double, double, const RayLanes&, unsigned) { return 0; }
unsigned planeHits(double, double, double, double, double, double, const RayLanes&, unsigned) { return 0; }

#endif

}  // namespace raygrid
