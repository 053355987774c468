// Compiled for AVX-512 (src/raygrid/CMakeLists.txt), called only where lightLanesAvailable().
#include "raygrid/render/light_lanes.h"

#ifdef __AVX512F__
#include <limits>
#include <numbers>

#include "raygrid/math/avx512_intrinsics.h"
#include "raygrid/math/cpu_features.h"
#include "raygrid/math/sin_cos_series.h"
#endif

namespace raygrid {

#ifdef __AVX512F__

bool lightLanesAvailable() { return cpuHasAvx512(); }

namespace {

// Each line below is the scalar code's operation in the same order, lane by lane, so that every
// lane rounds as the scalar functions do (the file is built without FMA contraction).
using V = __m512d;
using M = __mmask8;

V set(double x) { return _mm512_set1_pd(x); }
V load(const double* lanes) { return _mm512_load_pd(lanes); }
V add(V a, V b) { return _mm512_add_pd(a, b); }
V sub(V a, V b) { return _mm512_sub_pd(a, b); }
V mul(V a, V b) { return _mm512_mul_pd(a, b); }
V div(V a, V b) { return _mm512_div_pd(a, b); }
V sqrt(V a) { return _mm512_sqrt_pd(a); }
V neg(V a) { return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(INT64_MIN))); }
// std::max(0.0, x), which gives 0 for a NaN x, as maxpd(x, 0) does.
V maxZero(V x) { return _mm512_max_pd(x, _mm512_setzero_pd()); }
// Where m is set a, elsewhere b.
V pick(M m, V a, V b) { return _mm512_mask_blend_pd(m, b, a); }
M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
M le(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
M gt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
M ge(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
M eq(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }

struct V3 {
  V x, y, z;
};
V3 load3(const double (*lanes)[HitLanes::kWidth]) { return {load(lanes[0]), load(lanes[1]), load(lanes[2])}; }
V3 set3(const double* c) { return {set(c[0]), set(c[1]), set(c[2])}; }
V dot(const V3& a, const V3& b) { return add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z)); }
V3 mul3(const V3& a, const V3& b) { return {mul(a.x, b.x), mul(a.y, b.y), mul(a.z, b.z)}; }
V3 scale(const V3& a, V s) { return {mul(a.x, s), mul(a.y, s), mul(a.z, s)}; }
V3 pick3(M m, const V3& a, const V3& b) { return {pick(m, a.x, b.x), pick(m, a.y, b.y), pick(m, a.z, b.z)}; }
void store3(double (*lanes)[LightLaneSamples::kWidth], int first, const V3& a) {
  _mm512_store_pd(lanes[0] + first, a.x);
  _mm512_store_pd(lanes[1] + first, a.y);
  _mm512_store_pd(lanes[2] + first, a.z);
}

// shadingPower(x, n) lane by lane, for integers n <= 2^20 and x in [0, 1]. Each step's masks
// come from n alone, so the squarings are the only chain; a lane the scalar form would have
// returned from (result · 0, its base about to fall below 1e-150) keeps that answer, and its base
// stays at 1e-150, short of the subnormals (a hundred cycles a multiplication).
V power(V x, __m512i n) {
  const auto highest = std::uint64_t(_mm512_reduce_or_epi64(n));
  const V floor = set(1e-150);
  V result = set(1.0), base = x, early = _mm512_setzero_pd();
  M done = 0;
  for (int i = 0; highest >> i; ++i) {
    const M odd = M(_mm512_test_epi64_mask(n, _mm512_set1_epi64(1ll << i)) & ~done);
    result = _mm512_mask_mul_pd(result, odd, result, base);
    if (!(highest >> (i + 1))) break;
    // The lanes with a higher bit left: where the scalar form squares its base.
    const M more = _mm512_cmpge_epu64_mask(n, _mm512_set1_epi64(2ll << i));
    const V squared = mul(base, base);
    const M small = M(more & ~done & lt(squared, floor));
    early = pick(small, mul(result, _mm512_setzero_pd()), early);
    done |= small;
    base = _mm512_max_pd(squared, floor);
  }
  return pick(done, early, result);
}

// The same exponent in every lane.
V power(V x, std::uint32_t n) { return power(x, _mm512_set1_epi64(n)); }

// sinCos2Pi, lane by lane: the quarter turn by truncation, the series by Horner's scheme.
void sinCos2Pi(V u, V& cosine, V& sine) {
  const __m256i q = _mm512_cvttpd_epi32(add(mul(u, set(4.0)), set(0.5)));
  const V x = mul(sub(u, mul(set(0.25), _mm512_cvtepi32_pd(q))), set(2 * std::numbers::pi)), x2 = mul(x, x);
  V s = _mm512_setzero_pd(), c = _mm512_setzero_pd();
  for (const double k : kSinSeries) s = add(mul(s, x2), set(k));
  for (const double k : kCosSeries) c = add(mul(c, x2), set(k));
  s = mul(s, x);
  const __m512i quarter = _mm512_and_si512(_mm512_cvtepi32_epi64(q), _mm512_set1_epi64(3));
  const M q1 = _mm512_cmpeq_epi64_mask(quarter, _mm512_set1_epi64(1));
  const M q2 = _mm512_cmpeq_epi64_mask(quarter, _mm512_set1_epi64(2));
  const M q3 = _mm512_cmpeq_epi64_mask(quarter, _mm512_set1_epi64(3));
  // 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
  cosine = pick(q1, neg(s), pick(q2, neg(c), pick(q3, s, c)));
  sine = pick(q1, c, pick(q2, neg(s), pick(q3, neg(c), s)));
}

}  // namespace

void uniformLanes(const std::uint64_t* keys, std::uint32_t dimension, double* out) {
  // RandomStream::uniform: mix64(key + 0x632BE59BD9B4E019 · (dimension + 1)), its top 53 bits
  // times 2^-53; mix64 is SplitMix64's finalizer (math/random.h).
  const auto constant = [](std::uint64_t c) { return _mm512_set1_epi64(std::int64_t(c)); };
  __m512i z =
      _mm512_add_epi64(_mm512_loadu_si512(keys), constant(0x632BE59BD9B4E019ull * (std::uint64_t(dimension) + 1)));
  z = _mm512_add_epi64(z, constant(0x9E3779B97F4A7C15ull));
  z = _mm512_mullo_epi64(_mm512_xor_si512(z, _mm512_srli_epi64(z, 30)), constant(0xBF58476D1CE4E5B9ull));
  z = _mm512_mullo_epi64(_mm512_xor_si512(z, _mm512_srli_epi64(z, 27)), constant(0x94D049BB133111EBull));
  z = _mm512_xor_si512(z, _mm512_srli_epi64(z, 31));
  // Below 2^53: converted exactly, as the scalar conversion does.
  _mm512_storeu_pd(out, _mm512_mul_pd(_mm512_cvtepu64_pd(_mm512_srli_epi64(z, 11)), set(0x1.0p-53)));
}

unsigned sampleLightLanes(const LaneLight& light, const HitLanes& hits, LightLaneSamples& samples, int group) {
  const int first = group * HitLanes::kWidth;
  const M live = M((1u << hits.count) - 1);
  const V zero = _mm512_setzero_pd(), one = set(1.0);
  const V3 p = load3(hits.p), n = load3(hits.n);

  // viewLight.
  V3 w;
  V3 toCentre{zero, zero, zero};
  V d = zero, factor = one, sinAlpha = zero, cosAlpha = one, distance;
  M valid;
  if (light.directional) {
    w = set3(light.axis);
    distance = set(std::numeric_limits<double>::infinity());
    valid = live;
  } else {
    const V3 position = set3(light.position);
    toCentre = {sub(position.x, p.x), sub(position.y, p.y), sub(position.z, p.z)};
    d = sqrt(dot(toCentre, toCentre));
    distance = d;
    valid = M(live & ~eq(d, zero));
    w = scale(toCentre, div(one, d));
    // attenuation(): 1 + 0·d + 0·d² is 1 (or NaN, which gives 1 too) whatever d, so a light
    // without falloff needs none of it.
    if (light.atten[0] != 1 || light.atten[1] != 0 || light.atten[2] != 0) {
      const V denom = add(add(set(light.atten[0]), mul(set(light.atten[1]), d)), mul(mul(set(light.atten[2]), d), d));
      factor = pick(eq(denom, one), one, pick(gt(denom, zero), div(one, denom), one));
    }
    if (light.spot) {
      const V cosTheta = dot(V3{neg(w.x), neg(w.y), neg(w.z)}, set3(light.axis));
      valid &= M(~lt(cosTheta, set(light.cosCutoff)));
      if (light.spotDropoff != 0) factor = mul(factor, power(maxZero(cosTheta), std::uint32_t(light.spotDropoff)));
    }
    if (light.radius > 0) {
      const V radius = set(light.radius);
      const M sphere = gt(d, radius);
      const V sinA = div(radius, d);
      const V cosA = sqrt(maxZero(sub(one, mul(sinA, sinA))));
      factor = _mm512_mask_mul_pd(factor, sphere, factor, div(set(2.0), add(one, cosA)));
      sinAlpha = pick(sphere, sinA, zero);
      cosAlpha = pick(sphere, cosA, one);
    }
  }
  // LightView::below.
  const V nw = dot(n, w);
  const M cone = gt(sinAlpha, zero);
  const M below = M((cone & lt(nw, sub(neg(sinAlpha), set(light.belowSlack)))) | (~cone & le(nw, zero)));
  const M candidates = M(valid & ~below);
  if (!candidates) {
    // Rays no lane traces, finite: a packet reads the group's lanes beside the other group's rays.
    store3(samples.ray.o, first, p);
    store3(samples.ray.d, first, n);
    _mm512_store_pd(samples.ray.tmax + first, one);
    store3(samples.carried, first, {zero, zero, zero});
    for (int a = 0; a < 3; ++a) samples.negative[group][a] = 0;
    return 0;
  }

  // sampleLight: a sphere light's direction over its cone (sampleConeUniform in Frame::fromZ(w)).
  V3 dir = w;
  V along = distance;
  if (M(candidates & cone)) {
    const V u1 = load(samples.u[0] + first), u2 = load(samples.u[1] + first);
    const V cosT = add(sub(one, u1), mul(u1, cosAlpha));
    const V sinT = sqrt(maxZero(sub(one, mul(cosT, cosT))));
    V cs, sn;
    sinCos2Pi(u2, cs, sn);
    const V3 local{mul(sinT, cs), mul(sinT, sn), cosT};
    const V sign =
        _mm512_castsi512_pd(_mm512_or_si512(_mm512_and_si512(_mm512_castpd_si512(w.z), _mm512_set1_epi64(INT64_MIN)),
                                            _mm512_castpd_si512(one)));  // copysign(1, w.z)
    const V a = div(set(-1.0), add(sign, w.z));
    const V b = mul(mul(w.x, w.y), a);
    const V3 fs{add(one, mul(mul(mul(sign, w.x), w.x), a)), mul(sign, b), mul(neg(sign), w.x)};
    const V3 ft{b, add(sign, mul(mul(w.y, w.y), a)), neg(w.y)};
    const V3 sampled{add(add(mul(fs.x, local.x), mul(ft.x, local.y)), mul(w.x, local.z)),
                     add(add(mul(fs.y, local.x), mul(ft.y, local.y)), mul(w.y, local.z)),
                     add(add(mul(fs.z, local.x), mul(ft.z, local.y)), mul(w.z, local.z))};
    // Distance to the near side of the sphere along the sampled direction.
    const V tca = dot(toCentre, sampled);
    const V d2 = sub(mul(d, d), mul(tca, tca));
    const V radius = set(light.radius);
    const V near = sub(tca, sqrt(maxZero(sub(mul(radius, radius), d2))));
    dir = pick3(cone, sampled, dir);
    along = pick(cone, near, along);
  }
  const V3 lightDiffuse = scale(set3(light.diffuse), factor), lightSpecular = scale(set3(light.specular), factor);

  // litSample.
  const V ndotl = dot(n, dir);
  M lit = M(candidates & ~le(ndotl, zero));
  V3 carried = scale(mul3(load3(hits.diffuse), lightDiffuse), ndotl);
  if (M(lit & hits.specularOn)) {
    const V3 in{neg(dir.x), neg(dir.y), neg(dir.z)};
    const V twice = mul(set(2.0), dot(in, n));
    const V3 mirror{sub(in.x, mul(n.x, twice)), sub(in.y, mul(n.y, twice)), sub(in.z, mul(n.z, twice))};
    const V rv = dot(mirror, load3(hits.v));
    const M highlight = M(lit & hits.specularOn & gt(rv, zero));
    if (highlight) {
      const __m512i e = _mm512_maskz_loadu_epi64(highlight, hits.shininess);
      const V3 term = scale(mul3(load3(hits.specular), lightSpecular), power(rv, e));
      carried = {_mm512_mask_add_pd(carried.x, highlight, carried.x, term.x),
                 _mm512_mask_add_pd(carried.y, highlight, carried.y, term.y),
                 _mm512_mask_add_pd(carried.z, highlight, carried.z, term.z)};
    }
  }
  carried = mul3(load3(hits.weight), carried);
  if (hits.shadowRays > 1) carried = scale(carried, set(1.0 / double(hits.shadowRays)));
  // maxComponent's std::max({x, y, z}): keeps the first of equal or unordered values.
  const V most = _mm512_max_pd(carried.z, _mm512_max_pd(carried.y, carried.x));
  lit &= M(~le(most, zero));

  // offsetRayOrigin: off the surface along the geometric normal, to the side the ray leaves by.
  const V3 ng = load3(hits.ng);
  const M out = ge(dot(ng, dir), zero);
  const V3 push = scale(ng, load(hits.offset));
  const V3 origin{pick(out, add(p.x, push.x), sub(p.x, push.x)), pick(out, add(p.y, push.y), sub(p.y, push.y)),
                  pick(out, add(p.z, push.z), sub(p.z, push.z))};
  store3(samples.ray.o, first, origin);
  store3(samples.ray.d, first, dir);
  _mm512_store_pd(samples.ray.tmax + first, along);
  store3(samples.carried, first, carried);
  samples.negative[group][0] = lt(dir.x, zero);
  samples.negative[group][1] = lt(dir.y, zero);
  samples.negative[group][2] = lt(dir.z, zero);
  return lit;
}

#else  // not built for AVX-512 (another processor family): never called

bool lightLanesAvailable() { return false; }
unsigned sampleLightLanes(const LaneLight&, const HitLanes&, LightLaneSamples&, int) { return 0; }
void uniformLanes(const std::uint64_t*, std::uint32_t, double*) {}

#endif

}  // namespace raygrid
