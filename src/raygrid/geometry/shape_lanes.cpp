// Compiled for AVX-512 (src/raygrid/CMakeLists.txt), called only where shapeLanesAvailable().
#include "raygrid/geometry/shape_lanes.h"

#ifdef __AVX512F__
#include <cstdint>

#include "raygrid/geometry/sphere_disc_lanes.h"
#include "raygrid/math/avx512_intrinsics.h"
#include "raygrid/math/cpu_features.h"
#endif

namespace raygrid {

#ifdef __AVX512F__

bool shapeLanesAvailable() { return cpuHasAvx512(); }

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

unsigned crossGlassSpheres(const GlassSphere* spheres, int count, const RayLanes& rays, unsigned todo, int maxCrossings,
                           const double (*weight)[RayLanes::kWidth], double (*reaching)[RayLanes::kWidth],
                           unsigned& walks, unsigned& crossed) {
  using L = Lanes;
  walks = 0;
  crossed = 0;
  return inHalves(todo, [&](int k) {
    V o[3] = {at(rays.o[0], k), at(rays.o[1], k), at(rays.o[2], k)};
    const V d[3] = {at(rays.d[0], k), at(rays.d[1], k), at(rays.d[2], k)};
    V w[3] = {at(weight[0], k), at(weight[1], k), at(weight[2], k)};
    V tmax = at(rays.tmax, k);
    const V zero = L::zero(), one = L::set1(1.0);
    // The light's point, where the limit is finite: ray.at(tmax).
    const __mmask8 finite = _mm512_cmp_pd_mask(_mm512_abs_pd(tmax), L::set1(__builtin_inf()), _CMP_LT_OQ);
    V target[3];
    for (int a = 0; a < 3; ++a) target[a] = L::select(finite, L::add(o[a], L::mul(d[a], tmax)), zero);
    __mmask8 active = __mmask8(todo >> k), reached = 0;
    for (int crossing = 0; crossing < maxCrossings && active; ++crossing) {
      walks += unsigned(__builtin_popcount(active));
      // World::intersectTransmissive over the spheres: a later one takes a hit only if nearer.
      V nearest = tmax, t;
      __mmask8 hit = 0, of[8] = {};
      for (int i = 0; i < count; ++i) {
        const GlassSphere& s = spheres[i];
        const __mmask8 m = __mmask8(roundSphereHitLanes<L>(o[0], o[1], o[2], d[0], d[1], d[2], s.centre[0], s.centre[1],
                                                           s.centre[2], s.radius, nearest, t) &
                                    active);
        nearest = L::select(m, t, nearest);
        for (int j = 0; j < i; ++j) of[j] = __mmask8(of[j] & ~m);
        of[i] = m;
        hit |= m;
      }
      reached |= __mmask8(active & ~hit);
      if (crossing == 0) crossed |= unsigned(hit) << k;
      active = hit;
      if (!active) break;
      // w *= transmission; a ray left with no light in any channel ends dark.
      V centre[3] = {zero, zero, zero}, radius = zero, scale = zero;
      for (int i = 0; i < count; ++i) {
        if (!of[i]) continue;
        const GlassSphere& s = spheres[i];
        for (int a = 0; a < 3; ++a) {
          w[a] = _mm512_mask_mul_pd(w[a], of[i], w[a], L::set1(s.transmission[a]));
          centre[a] = L::select(of[i], L::set1(s.centre[a]), centre[a]);
        }
        radius = L::select(of[i], L::set1(s.radius), radius);
        scale = L::select(of[i], L::set1(s.offsetScale), scale);
      }
      const V most = _mm512_max_pd(w[2], _mm512_max_pd(w[1], w[0]));
      active = __mmask8(active & ~_mm512_cmp_pd_mask(most, zero, _CMP_LE_OQ));
      // The point projected onto the sphere (Sphere::project), its normal (Sphere::normalAt).
      V q[3], p[3], n[3];
      for (int a = 0; a < 3; ++a) q[a] = L::sub(L::add(o[a], L::mul(d[a], nearest)), centre[a]);
      const auto unit = [&](const V* v, V* out) {
        const V len = L::sqrt(L::add(L::add(L::mul(v[0], v[0]), L::mul(v[1], v[1])), L::mul(v[2], v[2])));
        const __mmask8 positive = L::gt(len, zero);
        const V inv = L::div(one, len);
        for (int a = 0; a < 3; ++a) out[a] = L::select(positive, L::mul(v[a], inv), v[a]);
      };
      V u[3];
      unit(q, u);
      for (int a = 0; a < 3; ++a) p[a] = L::add(centre[a], L::mul(u[a], radius));
      for (int a = 0; a < 3; ++a) q[a] = L::sub(p[a], centre[a]);
      unit(q, n);
      // offsetRayOrigin: 2^-32 of max({max |p|, scale, 2^-900}), to the side the ray goes on.
      V magnitude = _mm512_abs_pd(p[0]);
      magnitude = _mm512_max_pd(_mm512_abs_pd(p[1]), magnitude);
      magnitude = _mm512_max_pd(_mm512_abs_pd(p[2]), magnitude);
      magnitude = _mm512_max_pd(scale, magnitude);
      magnitude = _mm512_max_pd(L::set1(0x1.0p-900), magnitude);
      magnitude = L::mul(L::set1(0x1.0p-32), magnitude);
      const V facing = L::add(L::add(L::mul(n[0], d[0]), L::mul(n[1], d[1])), L::mul(n[2], d[2]));
      const __mmask8 ahead = _mm512_cmp_pd_mask(facing, zero, _CMP_GE_OQ);
      for (int a = 0; a < 3; ++a) {
        const V push = L::mul(n[a], magnitude);
        o[a] = L::select(ahead, L::add(p[a], push), L::sub(p[a], push));
      }
      const V left = L::add(L::add(L::mul(L::sub(target[0], o[0]), d[0]), L::mul(L::sub(target[1], o[1]), d[1])),
                            L::mul(L::sub(target[2], o[2]), d[2]));
      tmax = L::select(finite, left, tmax);
    }
    // Only the lanes that crossed: the others may be another packet's.
    const auto met = __mmask8(crossed >> k);
    if (met)
      for (int a = 0; a < 3; ++a) _mm512_mask_store_pd(reaching[a] + k, met, w[a]);
    return unsigned(reached);
  });
}

#else  // not built for AVX-512 (another processor family): never called

bool shapeLanesAvailable() { return false; }
unsigned roundSphereHits(double, double, double, double, const RayLanes&, unsigned) { return 0; }
unsigned planeHits(double, double, double, double, double, double, const RayLanes&, unsigned) { return 0; }
unsigned crossGlassSpheres(const GlassSphere*, int, const RayLanes&, unsigned, int, const double (*)[RayLanes::kWidth],
                           double (*)[RayLanes::kWidth], unsigned& walks, unsigned& crossed) {
  walks = 0;
  crossed = 0;
  return 0;
}

#endif

}  // namespace raygrid
