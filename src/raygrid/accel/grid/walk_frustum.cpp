// The frustum walk of walk_frustum.h, compiled for AVX-512 (F, DQ, VL) for this file alone
// (src/raygrid/CMakeLists.txt) and called only where available(). It includes nothing but the
// intrinsics, its own header, the lanes template and the processor check's declarations, and uses
// no library function: an inline function compiled here could stand in for the baseline copy
// elsewhere.
#include "raygrid/accel/grid/walk_frustum.h"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
#include "raygrid/geometry/sphere_disc_lanes.h"
#include "raygrid/geometry/triangle_lanes.h"
#include "raygrid/math/avx512_intrinsics.h"
#include "raygrid/math/cpu_features.h"
#define RAYGRID_FRUSTUM_KERNEL 1
#endif

namespace raygrid::frustum {

#ifdef RAYGRID_FRUSTUM_KERNEL
namespace {

constexpr double kInf = __builtin_inf();
// gridref's and gridleaf's bits (grid.h; walk_packet.cpp checks them).
constexpr std::uint32_t kSphereBit = 0x80000000u, kMultiCellBit = 0x40000000u, kIndexMask = 0x3fffffffu;
constexpr std::uint32_t kBlocked = 0x80000000u, kOffsetMask = 0x7fffffffu;
// A leaf of at least kFewRaysMinRefs references met by at most kFewRays rays of the packet goes ray
// by ray, four triangles a test (fewRays), rather than one triangle a test against the packet's
// lanes: below that size the groups' assembly costs what it saves (docs/performance.md, "Levers
// tried").
constexpr int kFewRays = 3;
constexpr std::uint32_t kFewRaysMinRefs = 8;

using V = __m512d;

// AVX-512's lanes for intersectTriangleLanes: eight (__m512d, a packet's rays against one
// triangle) or four (__m256d with AVX-512 VL, one ray against four triangles), comparisons giving
// masks, with the SSE2 comparisons' predicates (ordered for <, >; unordered for !=, "not less",
// "not greater") so that NaN lanes answer as there. No FMA: -ffp-contract=off, and every
// operation is one instruction (GCC's operators on vector types are).
template <int kLanes>
struct LaneType;
template <>
struct LaneType<8> {
  using W = __m512d;
};
template <>
struct LaneType<4> {
  using W = __m256d;
};
template <int kLanes>
struct LanesOf {
  using W = typename LaneType<kLanes>::W;
  static constexpr bool kWide = kLanes == 8;
  static W add(W a, W b) { return a + b; }
  static W sub(W a, W b) { return a - b; }
  static W mul(W a, W b) { return a * b; }
  static W div(W a, W b) { return a / b; }
  static W set1(double x) {
    if constexpr (kWide)
      return _mm512_set1_pd(x);
    else
      return _mm256_set1_pd(x);
  }
  static W load(const double* p) {
    if constexpr (kWide)
      return _mm512_load_pd(p);
    else
      return _mm256_load_pd(p);
  }
  static W zero() { return W{}; }
  static W abs(W a) {
    if constexpr (kWide)
      return _mm512_abs_pd(a);
    else
      return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a);
  }
  template <int kPredicate>
  static __mmask8 cmp(W a, W b) {
    if constexpr (kWide)
      return _mm512_cmp_pd_mask(a, b, kPredicate);
    else
      return _mm256_cmp_pd_mask(a, b, kPredicate);
  }
  static __mmask8 andMask(__mmask8 a, __mmask8 b) { return __mmask8(a & b); }
  static __mmask8 neq(W a, W b) { return cmp<_CMP_NEQ_UQ>(a, b); }
  static __mmask8 lt(W a, W b) { return cmp<_CMP_LT_OS>(a, b); }
  static __mmask8 gt(W a, W b) { return cmp<_CMP_GT_OS>(a, b); }
  static __mmask8 nlt(W a, W b) { return cmp<_CMP_NLT_US>(a, b); }
  static __mmask8 ngt(W a, W b) { return cmp<_CMP_NGT_US>(a, b); }
  static int movemask(__mmask8 m) { return m; }
  // For roundSphereHitLanes (eight lanes only).
  static W sqrt(W a) { return _mm512_sqrt_pd(a); }
  static W neg(W a) { return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), sign())); }
  static W copySign(W magnitude, W s) {
    const __m512i m = _mm512_castpd_si512(magnitude), from = _mm512_castpd_si512(s);
    return _mm512_castsi512_pd(_mm512_or_si512(_mm512_and_si512(from, sign()), _mm512_andnot_si512(sign(), m)));
  }
  static W select(__mmask8 m, W a, W b) { return _mm512_mask_blend_pd(m, b, a); }
  static __mmask8 orMask(__mmask8 a, __mmask8 b) { return __mmask8(a | b); }
  static __mmask8 eq(W a, W b) { return cmp<_CMP_EQ_OQ>(a, b); }
  static __m512i sign() { return _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ull)); }
  static void store(double* p, W a) {
    if constexpr (kWide)
      _mm512_store_pd(p, a);
    else
      _mm256_store_pd(p, a);
  }
};
using Lanes512 = LanesOf<8>;
using Lanes256 = LanesOf<4>;

inline V ld(const double* p) { return _mm512_load_pd(p); }
inline V set(double x) { return _mm512_set1_pd(x); }
// a > b ? a : b and a < b ? a : b, lane by lane: the scalar code's forms (a NaN a keeps b).
inline V keepGreater(V a, V b) { return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(a, b, _CMP_GT_OQ), b, a); }
inline V keepLess(V a, V b) { return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(a, b, _CMP_LT_OQ), b, a); }
inline unsigned le(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
inline int lowest(unsigned m) { return __builtin_ctz(m); }
inline int count(unsigned m) { return __builtin_popcount(m); }
inline int imin(int a, int b) { return a < b ? a : b; }
inline int imax(int a, int b) { return a > b ? a : b; }
// The cell holding coordinate x on an axis of n cells from lo, clamped (Grid::walk's cellAt).
inline int cellOf(double x, double lo, double ics, int n) {
  double c = (x - lo) * ics;
  c = c < 0.0 ? 0.0 : c;
  c = c > double(n - 1) ? double(n - 1) : c;
  return int(c);
}

// One level as the slices see it: the top grid, or the nested grid of one top cell.
struct Level {
  double lo[3], cs[3], ics[3];
  int n[3];
};

template <int N>
struct Packet {
  static constexpr int kBlocks = N / 8;
  alignas(64) double o[3][N], d[3][N], inv[3][N];
  alignas(64) double base[3][N], delta[3][N];  // the top level's faces: face j of axis x at base + j·delta
  alignas(64) double tcur[N], tend[N];         // how far each ray has come, where it ends (its clip)
  alignas(64) double tmax[N];
  alignas(64) double limit[N];  // exclusive bound for hits: tmax, then just above the best t
  alignas(64) double stop[N];   // the best t, tmax while there is none: the ray is done past it
  alignas(64) double t[N], u[N], v[N];
  std::uint32_t ref[N];
  // The per-packet mailbox: the rays that have tested each of the last multi-cell triangles and
  // spheres met (direct mapped by the reference's low bits). Testing a ray against one again
  // cannot change its answer (its limit only fell since), so those rays skip it.
  static constexpr int kMailSlots = 64;
  std::uint32_t mailRef[kMailSlots];
  unsigned mailRays[kMailSlots];
  unsigned found = 0, alive = 0;
  std::uint64_t cells = 0, tests = 0;
};

template <int N, bool kAny>
struct Walk {
  const View& g;
  Packet<N>& p;
  int a, lat[2], sign[3];
  unsigned leapViaA = 0;    // the top level's last leap: the rays that left through face a
  int leapRank = 0;         // and the rank of the slice beyond that face
  unsigned startFirst = 0;  // the rays that start in the top level's first slice

  // The references refs[0, count) (triangles first, then spheres, in key order; a repeated
  // triangle is the leaf's pair padding) against the rays of `mask`, each with its limit, as the
  // visitors' leaf loop tests them; returns the rays of mask still needing more (occluded: those
  // not hit).
  unsigned testRefs(const std::uint32_t* refs, std::uint32_t n, unsigned mask) {
    std::uint32_t i = 0, previous = kSphereBit;
    if (n >= kFewRaysMinRefs && count(mask) <= kFewRays) {
      // i: the first sphere, where the loop below stops at once.
      i = fewRays(refs, n, mask);
      if constexpr (kAny) {
        mask &= ~p.found;
        if (!mask) return 0;
      }
    }
    for (; i < n; ++i) {
      const std::uint32_t ref = refs[i];
      if (ref & kSphereBit) break;
      if (ref == previous) continue;
      previous = ref;
      const unsigned rays = mailed(ref, mask);
      if (!rays) continue;
      const double* tri = g.triangles + std::size_t(ref & kIndexMask) * 9;
      const V p0x = set(tri[0]), p0y = set(tri[1]), p0z = set(tri[2]);
      const V e1x = set(tri[3]), e1y = set(tri[4]), e1z = set(tri[5]);
      const V e2x = set(tri[6]), e2y = set(tri[7]), e2z = set(tri[8]);
      for (int b = 0; b < Packet<N>::kBlocks; ++b) {
        const unsigned mb = rays >> (8 * b) & 0xffu;
        if (!mb) continue;
        const int k0 = 8 * b;
        p.tests += std::uint64_t(count(mb));
        alignas(64) double ht[8], hu[8], hv[8];
        unsigned hit =
            unsigned(intersectTriangleLanes<Lanes512>(e1x, e1y, e1z, e2x, e2y, e2z, p0x, p0y, p0z, ld(p.o[0] + k0),
                                                      ld(p.o[1] + k0), ld(p.o[2] + k0), ld(p.d[0] + k0),
                                                      ld(p.d[1] + k0), ld(p.d[2] + k0), ld(p.limit + k0), ht, hu, hv)) &
            mb;
        if (hit) answer(k0, hit, mask, ld(ht), ld(hu), ld(hv), ref);
      }
      if (kAny && !mask) return 0;
    }
    for (; i < n; ++i) {
      const std::uint32_t ref = refs[i];
      // A sphere in several cells through the mailbox, as a triangle.
      const unsigned rays = mailed(ref, mask);
      if (!rays) continue;
      p.tests += std::uint64_t(count(rays));
      if (const double* s = roundSphere(ref & kIndexMask)) {
        // In lanes, with intersectSphere's operations: the same hits and t.
        for (int b = 0; b < Packet<N>::kBlocks; ++b) {
          const unsigned mb = rays >> (8 * b) & 0xffu;
          if (!mb) continue;
          const int k0 = 8 * b;
          V t;
          const unsigned hit = unsigned(roundSphereHitLanes<Lanes512>(ld(p.o[0] + k0), ld(p.o[1] + k0), ld(p.o[2] + k0),
                                                                      ld(p.d[0] + k0), ld(p.d[1] + k0), ld(p.d[2] + k0),
                                                                      s[0], s[1], s[2], s[3], ld(p.limit + k0), t)) &
                               mb;
          if (hit) answer(k0, hit, mask, t, _mm512_setzero_pd(), _mm512_setzero_pd(), ref);
        }
        if (kAny && !mask) return 0;
        continue;
      }
      for (unsigned m = rays; m; m &= m - 1) {
        const int k = lowest(m);
        double t;
        if (!g.sphere(g.sphereContext, ref & kIndexMask, k, p.limit[k], t)) continue;
        if constexpr (kAny) {
          p.found |= 1u << k;
          mask &= ~(1u << k);
        } else {
          alignas(64) double one[8] = {t, t, t, t, t, t, t, t};
          const int k0 = k & ~7;
          accept(k0, 1u << (k - k0), ld(one), _mm512_setzero_pd(), _mm512_setzero_pd(), ref);
        }
      }
      if (kAny && !mask) return 0;
    }
    return mask;
  }

  // The rays of mask still to test reference `ref`: a reference in several cells goes through the
  // per-packet mailbox, which then holds them.
  unsigned mailed(std::uint32_t ref, unsigned mask) {
    if (!(ref & kMultiCellBit)) return mask;
    const int slot = int(ref & (Packet<N>::kMailSlots - 1));
    if (p.mailRef[slot] != ref) {
      p.mailRef[slot] = ref;
      p.mailRays[slot] = mask;
      return mask;
    }
    const unsigned rays = mask & ~p.mailRays[slot];
    p.mailRays[slot] |= rays;
    return rays;
  }

  // testRefs' triangles for the few rays of mask: four triangles a test, a ray in every lane of a
  // 256-bit register (a register of the packet's lanes against each triangle would be all but
  // empty: tree 11's thin branches leave one ray in most of their cells), each lane the scalar
  // test's arithmetic as in testRefs; the mailbox as there (a triangle every ray of mask has tested
  // is skipped). Hits are accepted as testRefs accepts them; returns the index of the first sphere,
  // n once every ray of an any-hit query is hit.
  std::uint32_t fewRays(const std::uint32_t* refs, std::uint32_t n, unsigned mask) {
    const double* tri[4];
    std::uint32_t triRef[4];
    int pending = 0;
    // The rays of mask not hit by a triangle of tri[0, pending); a short group repeats its first.
    const auto test = [&] {
      for (int j = pending; j < 4; ++j) tri[j] = tri[0];
      const auto row = [&](int c) { return _mm256_set_pd(tri[3][c], tri[2][c], tri[1][c], tri[0][c]); };
      const __m256d p0x = row(0), p0y = row(1), p0z = row(2), e1x = row(3), e1y = row(4), e1z = row(5);
      const __m256d e2x = row(6), e2y = row(7), e2z = row(8);
      for (unsigned m = mask; m; m &= m - 1) {
        const int k = lowest(m);
        p.tests += std::uint64_t(pending);
        alignas(32) double ht[4], hu[4], hv[4];
        unsigned hit = unsigned(intersectTriangleLanes<Lanes256>(
            e1x, e1y, e1z, e2x, e2y, e2z, p0x, p0y, p0z, _mm256_set1_pd(p.o[0][k]), _mm256_set1_pd(p.o[1][k]),
            _mm256_set1_pd(p.o[2][k]), _mm256_set1_pd(p.d[0][k]), _mm256_set1_pd(p.d[1][k]), _mm256_set1_pd(p.d[2][k]),
            _mm256_set1_pd(p.limit[k]), ht, hu, hv));
        if (!hit) continue;
        if constexpr (kAny) {
          p.found |= 1u << k;
        } else {
          // Lane by lane, as testRefs would meet them: each below the limit its predecessors left.
          for (hit &= (1u << pending) - 1; hit; hit &= hit - 1) {
            const int j = lowest(hit);
            if (!(ht[j] < p.limit[k])) continue;
            const int k0 = k & ~7;
            accept(k0, 1u << (k - k0), set(ht[j]), set(hu[j]), set(hv[j]), triRef[j]);
          }
        }
      }
      pending = 0;
      return mask & ~(kAny ? p.found : 0u);
    };
    std::uint32_t i = 0, previous = kSphereBit;
    for (; i < n; ++i) {
      const std::uint32_t ref = refs[i];
      if (ref & kSphereBit) break;
      if (ref == previous) continue;
      previous = ref;
      if (ref & kMultiCellBit) {
        const int slot = int(ref & (Packet<N>::kMailSlots - 1));
        if (p.mailRef[slot] == ref) {
          if (!(mask & ~p.mailRays[slot])) continue;
          p.mailRays[slot] |= mask;
        } else {
          p.mailRef[slot] = ref;
          p.mailRays[slot] = mask;
        }
      }
      triRef[pending] = ref;
      tri[pending++] = g.triangles + std::size_t(ref & kIndexMask) * 9;
      if (pending == 4 && !(mask = test())) return n;
    }
    if (pending) (void)test();
    return i;
  }

  // Sphere `index`'s centre and radius where it is round (tested in lanes), else null.
  const double* roundSphere(std::uint32_t index) const {
    if (!g.spheres) return nullptr;
    const double* s = g.spheres + std::size_t(index) * g.sphereStride;
    const auto* kind = reinterpret_cast<const unsigned char*>(s + 4);
    return kind[0] | kind[1] ? nullptr : s;
  }

  // Lanes `hit` of block k0 hit reference `ref` (at t, u, v): an any-hit query retires them from
  // mask, a nearest one accepts them.
  void answer(int k0, unsigned hit, unsigned& mask, V t, V u, V v, std::uint32_t ref) {
    if constexpr (kAny) {
      p.found |= hit << k0;
      mask &= ~(hit << k0);
    } else {
      accept(k0, hit, t, u, v, ref);
    }
  }

  // Hits (t < limit) of reference `ref` in the lanes `hit` of block k0: NearestVisitor::accept's
  // rule, equal t going to the smaller key.
  void accept(int k0, unsigned hit, V t, V u, V v, std::uint32_t ref) {
    const std::uint32_t key = ref & ~kMultiCellBit;
    const unsigned foundHere = p.found >> k0 & 0xffu;
    for (unsigned tie = _mm512_cmp_pd_mask(t, ld(p.t + k0), _CMP_EQ_OQ) & hit & foundHere; tie; tie &= tie - 1) {
      const int k = lowest(tie);
      if (key > p.ref[k0 + k]) hit &= ~(1u << k);
    }
    if (!hit) return;
    const __mmask8 m = __mmask8(hit);
    _mm512_mask_store_pd(p.t + k0, m, t);
    _mm512_mask_store_pd(p.u + k0, m, u);
    _mm512_mask_store_pd(p.v + k0, m, v);
    _mm512_mask_store_pd(p.stop + k0, m, t);
    // nextafter(t, +∞) for the positive, finite t of a hit.
    const V next = _mm512_castsi512_pd(_mm512_add_epi64(_mm512_castpd_si512(t), _mm512_set1_epi64(1)));
    _mm512_mask_store_pd(p.limit + k0, m, next);
    for (unsigned h = hit; h; h &= h - 1) p.ref[k0 + lowest(h)] = key;
    p.found |= hit << k0;
  }

  // Leaf `leaf` (Grid::Leaves) against the rays of mask.
  unsigned leaf(std::uint32_t leaf, unsigned mask) {
    const std::uint32_t first = g.leafOffsets[leaf];
    const std::uint32_t begin = (first & kOffsetMask) + (first & kBlocked ? 2 : 0);
    const std::uint32_t end = g.leafOffsets[leaf + 1] & kOffsetMask;
    return begin < end ? testRefs(g.leafRefs + begin, end - begin, mask) : mask;
  }

  // Whether leaf `leaf` holds a sphere (they come last in a leaf).
  bool hasSpheres(std::uint32_t leaf) const {
    const std::uint32_t begin = g.leafOffsets[leaf] & kOffsetMask, end = g.leafOffsets[leaf + 1] & kOffsetMask;
    return begin < end && (g.leafRefs[end - 1] & kSphereBit);
  }

  // The rays of mask that are done: occluded, or whose best t lies no further than tout.
  unsigned settled(unsigned mask, const double* tout) const {
    if constexpr (kAny) {
      return mask & p.found;
    } else {
      unsigned done = 0;
      for (int b = 0; b < Packet<N>::kBlocks; ++b) done |= le(ld(p.stop + 8 * b), ld(tout + 8 * b)) << (8 * b);
      return mask & done;
    }
  }

  // The first slice (as a rank: the slices in walking order) of level `l` holding any ray of
  // mask at t[k], by the faces faceBase[k] + j·faceDelta[k]: each ray's cell of the point, moved
  // by one where rounding put the point across a face; n when mask is empty. Every lane at once:
  // the integer-valued doubles round as the ints would.
  int firstRank(const Level& l, const double* faceBase, const double* faceDelta, const double* t, unsigned mask) const {
    const int n = l.n[a], sa = sign[a];
    const V last = set(double(n - 1)), step = set(double(sa));
    V least = set(double(n));
    for (int q = 0; q < Packet<N>::kBlocks; ++q) {
      const int k0 = 8 * q;
      const __mmask8 mq = __mmask8(mask >> k0);
      if (!mq) continue;
      const V tq = ld(t + k0), fb = ld(faceBase + k0), fd = ld(faceDelta + k0);
      const V x = _mm512_add_pd(ld(p.o[a] + k0), _mm512_mul_pd(ld(p.d[a] + k0), tq));
      V c = _mm512_mul_pd(_mm512_sub_pd(x, set(l.lo[a])), set(l.ics[a]));
      c = _mm512_min_pd(_mm512_max_pd(c, _mm512_setzero_pd()), last);
      V sd = _mm512_roundscale_pd(c, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
      const V one = set(1.0);
      const V faceIn = sa > 0 ? sd : _mm512_add_pd(sd, one), faceOut = sa > 0 ? _mm512_add_pd(sd, one) : sd;
      const __mmask8 openIn = _mm512_cmp_pd_mask(sd, sa > 0 ? _mm512_setzero_pd() : last, _CMP_EQ_OQ);
      const __mmask8 openOut = _mm512_cmp_pd_mask(sd, sa > 0 ? last : _mm512_setzero_pd(), _CMP_EQ_OQ);
      const V entry = _mm512_mask_blend_pd(openIn, _mm512_add_pd(fb, _mm512_mul_pd(faceIn, fd)), set(-kInf));
      const V exit = _mm512_mask_blend_pd(openOut, _mm512_add_pd(fb, _mm512_mul_pd(faceOut, fd)), set(kInf));
      const __mmask8 before = _mm512_cmp_pd_mask(tq, entry, _CMP_LT_OQ);
      const __mmask8 after = __mmask8(_mm512_cmp_pd_mask(tq, exit, _CMP_GT_OQ) & ~before);
      sd = _mm512_mask_sub_pd(sd, before, sd, step);
      sd = _mm512_mask_add_pd(sd, after, sd, step);
      sd = _mm512_min_pd(_mm512_max_pd(sd, _mm512_setzero_pd()), last);
      const V rank = sa > 0 ? sd : _mm512_sub_pd(last, sd);
      least = _mm512_mask_min_pd(least, mq, least, rank);
    }
    return int(_mm512_reduce_min_pd(least));
  }

  // The slices of level `l`, lanes of mask from lo[k] to hi[k] (faces of axis a at
  // faceBase[k] + j·faceDelta[k]). For every slice: each ray's part of it, [max(lo, entry),
  // min(hi, exit)] (the first and last slices open, as the single walk clamps its cells), and
  // the rectangle of cells between the least and greatest lateral coordinates of those parts'
  // ends, clamped; cells(slice, rb0, rb1, rc0, rc1, span, present, tin, tout, leapt) visits it and
  // returns those of the present rays still walking (a ray also stops after the slice where it
  // ends, or once settled). Where it sets `leapt`, it has moved rays' lo forwards (the
  // empty-space leap): the walk then goes on from the first slice of a ray still walking.
  template <class Cells>
  unsigned slices(const Level& l, const double* faceBase, const double* faceDelta, double* lo, const double* hi,
                  unsigned mask, Cells&& cells) {
    const int n = l.n[a], sa = sign[a];
    // Rays that all start in the top level's first slice need no search for it (run), at the
    // top level's call, which comes first.
    int r = mask & ~startFirst ? firstRank(l, faceBase, faceDelta, lo, mask) : 0;
    startFirst = 0;
    const int b = lat[0], c = lat[1];
    while (mask && r < n) {
      const int s = sa > 0 ? r : n - 1 - r;
      const double faceIn = sa > 0 ? s : s + 1, faceOut = sa > 0 ? s + 1 : s;
      alignas(64) double tin[N], tout[N];
      unsigned present = 0, ended = 0;
      V bLo = set(kInf), bHi = set(-kInf), cLo = set(kInf), cHi = set(-kInf);
      for (int q = 0; q < Packet<N>::kBlocks; ++q) {
        const int k0 = 8 * q;
        const V fb = ld(faceBase + k0), fd = ld(faceDelta + k0);
        const V entry = r == 0 ? set(-kInf) : _mm512_add_pd(fb, _mm512_mul_pd(set(faceIn), fd));
        const V exit = r == n - 1 ? set(kInf) : _mm512_add_pd(fb, _mm512_mul_pd(set(faceOut), fd));
        const V end = ld(hi + k0);
        const V t0 = keepGreater(entry, ld(lo + k0)), t1 = keepLess(exit, end);
        _mm512_store_pd(tin + k0, t0);
        _mm512_store_pd(tout + k0, t1);
        const unsigned mq = mask >> k0 & 0xffu;
        const __mmask8 in = __mmask8(le(t0, t1) & mq);
        present |= unsigned(in) << k0;
        ended |= (le(end, exit) & mq) << k0;
        const V ob = ld(p.o[b] + k0), db = ld(p.d[b] + k0), oc = ld(p.o[c] + k0), dc = ld(p.d[c] + k0);
        const V b0 = _mm512_add_pd(ob, _mm512_mul_pd(db, t0)), b1 = _mm512_add_pd(ob, _mm512_mul_pd(db, t1));
        const V c0 = _mm512_add_pd(oc, _mm512_mul_pd(dc, t0)), c1 = _mm512_add_pd(oc, _mm512_mul_pd(dc, t1));
        bLo = _mm512_mask_min_pd(bLo, in, bLo, _mm512_min_pd(b0, b1));
        bHi = _mm512_mask_max_pd(bHi, in, bHi, _mm512_max_pd(b0, b1));
        cLo = _mm512_mask_min_pd(cLo, in, cLo, _mm512_min_pd(c0, c1));
        cHi = _mm512_mask_max_pd(cHi, in, cHi, _mm512_max_pd(c0, c1));
      }
      bool leapt = false;
      if (present) {
        const double xbLo = _mm512_reduce_min_pd(bLo), xbHi = _mm512_reduce_max_pd(bHi);
        const double xcLo = _mm512_reduce_min_pd(cLo), xcHi = _mm512_reduce_max_pd(cHi);
        const int rb0 = cellOf(xbLo, l.lo[b], l.ics[b], l.n[b]), rb1 = cellOf(xbHi, l.lo[b], l.ics[b], l.n[b]);
        const int rc0 = cellOf(xcLo, l.lo[c], l.ics[c], l.n[c]), rc1 = cellOf(xcHi, l.lo[c], l.ics[c], l.n[c]);
        const double span[4] = {xbLo, xbHi, xcLo, xcHi};
        const unsigned left = cells(s, rb0, rb1, rc0, rc1, span, present, tin, tout, leapt) & present;
        mask = (mask & ~present) | left;
        mask &= ~settled(left, tout);
      }
      mask &= ~ended;
      if (!leapt) {
        ++r;
        continue;
      }
      // Every ray still walking left the leap's box through its far face along a: the walk goes
      // on from the slice beyond it, without finding each ray's slice.
      r = imax(r + 1, (mask & ~leapViaA) == 0 ? leapRank : firstRank(l, faceBase, faceDelta, lo, mask));
    }
    return mask;
  }

  // The nested grid of top cell tc (lower corner cellLo), rays of mask over [c0, c1].
  unsigned nested(const TopCell& tc, const double* cellLo, unsigned mask, double* c0, const double* c1) {
    Level l;
    for (int x = 0; x < 3; ++x) {
      l.lo[x] = cellLo[x];
      l.cs[x] = g.cs[x] / tc.n[x];
      l.ics[x] = tc.n[x] * g.ics[x];
      l.n[x] = tc.n[x];
    }
    alignas(64) double faceBase[N], faceDelta[N];
    for (int q = 0; q < Packet<N>::kBlocks; ++q) {
      const int k0 = 8 * q;
      const V inv = ld(p.inv[a] + k0);
      _mm512_store_pd(faceBase + k0, _mm512_mul_pd(_mm512_sub_pd(set(l.lo[a]), ld(p.o[a] + k0)), inv));
      _mm512_store_pd(faceDelta + k0, _mm512_mul_pd(set(l.cs[a]), inv));
    }
    const int b = lat[0], c = lat[1];
    const std::ptrdiff_t stride[3] = {1, l.n[0], std::ptrdiff_t(l.n[0]) * l.n[1]};
    return slices(l, faceBase, faceDelta, c0, c1, mask,
                  [&](int s, int rb0, int rb1, int rc0, int rc1, const double*, unsigned present, const double* tin,
                      const double* tout, bool&) -> unsigned {
                    unsigned left = present;
                    for (int jc = rc0; jc <= rc1; ++jc)
                      for (int jb = rb0; jb <= rb1; ++jb) {
                        const std::uint32_t leafIndex =
                            tc.firstLeaf + std::uint32_t(s * stride[a] + jb * stride[b] + jc * stride[c]);
                        ++p.cells;
                        if ((g.leafOffsets[leafIndex] & kOffsetMask) == (g.leafOffsets[leafIndex + 1] & kOffsetMask))
                          continue;
                        // The rays of the slice that cross the cell's lateral extent, grown by
                        // a 1024th of a cell on each side: these bounds are not the single
                        // walk's arithmetic (which never clips laterally), and a ray with no
                        // component across a face, put in this cell by cellOf, must stay in it
                        // whatever their rounding. Testing a ray that misses the cell changes
                        // nothing.
                        unsigned in = 0;
                        const double growB = l.cs[b] * 0x1p-10, growC = l.cs[c] * 0x1p-10;
                        const double bLo = l.lo[b] + jb * l.cs[b], cLo = l.lo[c] + jc * l.cs[c];
                        for (int q = 0; q < Packet<N>::kBlocks; ++q) {
                          const int k0 = 8 * q;
                          V t0 = ld(tin + k0), t1 = ld(tout + k0);
                          clipSlab(b, bLo - growB, bLo + l.cs[b] + growB, k0, t0, t1);
                          clipSlab(c, cLo - growC, cLo + l.cs[c] + growC, k0, t0, t1);
                          in |= le(t0, t1) << k0;
                        }
                        in &= left;
                        if (!in) continue;
                        (void)leaf(leafIndex, in);
                        if constexpr (kAny) {
                          left &= ~p.found;
                          if (!left) return 0;
                        }
                      }
                    return left;
                  });
  }

  // [t0, t1] of the rays of block k0 clipped to the slab [lo, hi] of axis x, as the single
  // walk clips a ray to a cell's box.
  void clipSlab(int x, double lo, double hi, int k0, V& t0, V& t1) const {
    const V inv = ld(p.inv[x] + k0), o = ld(p.o[x] + k0);
    const V tLo = _mm512_mul_pd(_mm512_sub_pd(set(lo), o), inv), tHi = _mm512_mul_pd(_mm512_sub_pd(set(hi), o), inv);
    const __mmask8 up = _mm512_cmp_pd_mask(inv, _mm512_setzero_pd(), _CMP_GE_OQ);
    const V tNear = _mm512_mask_blend_pd(up, tHi, tLo), tFar = _mm512_mask_blend_pd(up, tLo, tHi);
    t0 = keepGreater(tNear, t0);
    t1 = keepLess(tFar, t1);
  }

  // The top level: its slices, each occupied cell of a slice's rectangle whose box the frustum
  // meets tested against the rays that meet the box, over their part of the slice; an empty
  // rectangle at distance d ≥ 2 leaps the rays to where they leave the empty box it spans.
  void top(const std::uint8_t* distance) {
    const Level l{{g.lo[0], g.lo[1], g.lo[2]},
                  {g.cs[0], g.cs[1], g.cs[2]},
                  {g.ics[0], g.ics[1], g.ics[2]},
                  {g.n[0], g.n[1], g.n[2]}};
    const int b = lat[0], c = lat[1];
    const std::ptrdiff_t stride[3] = {1, g.n[0], std::ptrdiff_t(g.n[0]) * g.n[1]};
    p.alive = slices(l, p.base[a], p.delta[a], p.tcur, p.tend, p.alive,
                     [&](int s, int rb0, int rb1, int rc0, int rc1, const double* span, unsigned present,
                         const double* tin, const double* tout, bool& leapt) -> unsigned {
                       unsigned left = present;
                       int dmin = 255;
                       for (int jc = rc0; jc <= rc1; ++jc)
                         for (int jb = rb0; jb <= rb1; ++jb) {
                           int idx[3];
                           idx[a] = s;
                           idx[b] = jb;
                           idx[c] = jc;
                           const std::ptrdiff_t cell = s * stride[a] + jb * stride[b] + jc * stride[c];
                           ++p.cells;
                           const int d = distance[cell];
                           dmin = imin(dmin, d);
                           if (d != 0) continue;
                           const TopCell tc = g.cells[cell];
                           double cellLo[3], boxLo[3], boxHi[3];
                           const auto boxOn = [&](int x) {
                             cellLo[x] = g.lo[x] + idx[x] * g.cs[x];
                             const double frameLo = cellLo[x] - g.frameGrowth[x];
                             boxLo[x] = frameLo + tc.box[x] * g.boxStep[x];
                             boxHi[x] = frameLo + tc.box[3 + x] * g.boxStep[x];
                           };
                           // The box across the lateral axes first: the test beside the frustum needs
                           // only that; along a too only for the rays' clip.
                           boxOn(b);
                           boxOn(c);
                           // The whole frustum's part of the slice beside the box: no ray meets it.
                           if (boxHi[b] < span[0] || boxLo[b] > span[1] || boxHi[c] < span[2] || boxLo[c] > span[3])
                             continue;
                           const bool split = !(tc.n[0] == 1 && tc.n[1] == 1 && tc.n[2] == 1);
                           if (!split && !hasSpheres(tc.firstLeaf)) {
                             // Every present ray against a leaf of triangles: the box clip would only
                             // leave some out, and testing a ray that misses the box changes nothing
                             // (spheres, tested ray by ray, keep the clip).
                             (void)leaf(tc.firstLeaf, left);
                             if constexpr (kAny) {
                               left &= ~p.found;
                               if (!left) return 0;
                             }
                             continue;
                           }
                           boxOn(a);
                           alignas(64) double c0[N], c1[N];
                           unsigned in = 0;
                           for (int q = 0; q < Packet<N>::kBlocks; ++q) {
                             const int k0 = 8 * q;
                             V t0 = ld(tin + k0), t1 = ld(tout + k0);
                             for (int x = 0; x < 3; ++x) clipSlab(x, boxLo[x], boxHi[x], k0, t0, t1);
                             _mm512_store_pd(c0 + k0, t0);
                             _mm512_store_pd(c1 + k0, t1);
                             in |= le(t0, t1) << k0;
                           }
                           in &= left;
                           if (!in) continue;
                           if (tc.n[0] == 1 && tc.n[1] == 1 && tc.n[2] == 1)
                             (void)leaf(tc.firstLeaf, in);
                           else
                             (void)nested(tc, cellLo, in, c0, c1);
                           // A nearest-hit ray goes on through the slice's other cells, which it may cross
                           // before this one; an occluded one is done.
                           if constexpr (kAny) {
                             left &= ~p.found;
                             if (!left) return 0;
                           }
                         }
                       if (dmin >= 2) {
                         // Every cell of the rectangle is empty, and so is the box from it to dmin − 1 cells
                         // further along each axis in the rays' directions: each ray leaps to where it leaves
                         // that box (the single walk's leap, from the rectangle rather than the ray's cell).
                         const int fa = sign[a] > 0 ? s + dmin : s - dmin + 1;
                         const int fb = sign[b] > 0 ? rb1 + dmin : rb0 - dmin + 1;
                         const int fc = sign[c] > 0 ? rc1 + dmin : rc0 - dmin + 1;
                         // The rays that leave the box through face fa, and the rank of the slice
                         // beyond it, where they go on (their part of the slice before is the one
                         // point on the face).
                         unsigned viaA = 0;
                         for (int q = 0; q < Packet<N>::kBlocks; ++q) {
                           const int k0 = 8 * q;
                           const unsigned mq = present >> k0 & 0xffu;
                           if (!mq) continue;
                           const V la = _mm512_add_pd(ld(p.base[a] + k0), _mm512_mul_pd(set(fa), ld(p.delta[a] + k0)));
                           const V lb = _mm512_add_pd(ld(p.base[b] + k0), _mm512_mul_pd(set(fb), ld(p.delta[b] + k0)));
                           const V lc = _mm512_add_pd(ld(p.base[c] + k0), _mm512_mul_pd(set(fc), ld(p.delta[c] + k0)));
                           const V leap = keepLess(keepLess(la, lb), lc);
                           const __mmask8 forward = __mmask8(_mm512_cmp_pd_mask(leap, ld(tin + k0), _CMP_GT_OQ) & mq);
                           if (!forward) continue;
                           leapt = true;
                           viaA |= unsigned(_mm512_mask_cmp_pd_mask(forward, leap, la, _CMP_EQ_OQ)) << k0;
                           _mm512_mask_store_pd(p.tcur + k0, forward, leap);
                           // A ray whose leap reaches its end is done.
                           left &= ~(unsigned(_mm512_cmp_pd_mask(leap, ld(p.tend + k0), _CMP_GE_OQ) & forward) << k0);
                         }
                         leapViaA = viaA;
                         leapRank = sign[a] > 0 ? fa : l.n[a] - fa;
                       }
                       return left;
                     });
  }

  // The plan, then the outliers and the walk. False (nothing done) for a packet that cannot be
  // walked as one.
  bool run(const Rays& rays) {
    const unsigned todo = rays.todo;
    const int any = lowest(todo);
    // One octant: each axis's sign the same in every ray.
    for (int x = 0; x < 3; ++x) {
      unsigned neg = 0;
      for (int q = 0; q < Packet<N>::kBlocks; ++q)
        neg |= unsigned(_mm512_cmp_pd_mask(ld(rays.d[x] + 8 * q), _mm512_setzero_pd(), _CMP_LT_OQ)) << (8 * q);
      neg &= todo;
      if (neg != 0 && neg != todo) return false;
      sign[x] = neg ? -1 : 1;
    }
    double cross[3];
    for (int x = 0; x < 3; ++x) {
      const double dx = rays.d[x][any];
      cross[x] = (dx < 0 ? -dx : dx) * g.ics[x];
    }
    a = cross[0] >= cross[1] ? (cross[0] >= cross[2] ? 0 : 2) : (cross[1] >= cross[2] ? 1 : 2);
    lat[0] = (a + 1) % 3;
    lat[1] = (a + 2) % 3;
    unsigned zero = 0;
    for (int q = 0; q < Packet<N>::kBlocks; ++q)
      zero |= unsigned(_mm512_cmp_pd_mask(ld(rays.d[a] + 8 * q), _mm512_setzero_pd(), _CMP_EQ_OQ)) << (8 * q);
    if (zero & todo) return false;

    // The lanes; the single walk's slab clip to the grid box (Grid::walk, the same arithmetic:
    // a NaN bound fails its comparison and leaves the clip as it was) and faces.
    V t0[Packet<N>::kBlocks], t1[Packet<N>::kBlocks], tnA[Packet<N>::kBlocks];
    for (int q = 0; q < Packet<N>::kBlocks; ++q) {
      const int k0 = 8 * q;
      const V tm = ld(rays.tmax + k0);
      _mm512_store_pd(p.tmax + k0, tm);
      _mm512_store_pd(p.limit + k0, tm);
      _mm512_store_pd(p.stop + k0, tm);
      _mm512_store_pd(p.t + k0, set(kInf));
      t0[q] = _mm512_setzero_pd();
      t1[q] = tm;
      for (int x = 0; x < 3; ++x) {
        const V o = ld(rays.o[x] + k0), d = ld(rays.d[x] + k0);
        const V inv = _mm512_div_pd(set(1.0), d);
        _mm512_store_pd(p.o[x] + k0, o);
        _mm512_store_pd(p.d[x] + k0, d);
        _mm512_store_pd(p.inv[x] + k0, inv);
        V tn = _mm512_mul_pd(_mm512_sub_pd(set(g.lo[x]), o), inv);
        V tf = _mm512_mul_pd(_mm512_sub_pd(set(g.hi[x]), o), inv);
        const __mmask8 swap = _mm512_cmp_pd_mask(tn, tf, _CMP_GT_OQ);
        const V lo = _mm512_mask_blend_pd(swap, tn, tf), hi = _mm512_mask_blend_pd(swap, tf, tn);
        tn = lo;
        tf = hi;
        t0[q] = keepGreater(tn, t0[q]);
        if (x == a) tnA[q] = tn;
        t1[q] = keepLess(tf, t1[q]);
        // The single walk's faces: base = (lo − o)·inv, delta = cs·inv; ∞ and 0 where d = 0.
        const __mmask8 moves = _mm512_cmp_pd_mask(d, _mm512_setzero_pd(), _CMP_NEQ_UQ);
        _mm512_store_pd(p.base[x] + k0,
                        _mm512_mask_blend_pd(moves, set(kInf), _mm512_mul_pd(_mm512_sub_pd(set(g.lo[x]), o), inv)));
        _mm512_store_pd(p.delta[x] + k0, _mm512_maskz_mul_pd(moves, set(g.cs[x]), inv));
      }
      _mm512_store_pd(p.tcur + k0, t0[q]);
      // Rays from outside the grid that enter it through its near face along a: in its first slice.
      startFirst |= unsigned(_mm512_cmp_pd_mask(t0[q], tnA[q], _CMP_EQ_OQ) &
                             _mm512_cmp_pd_mask(t0[q], _mm512_setzero_pd(), _CMP_GT_OQ))
                    << k0;
      _mm512_store_pd(p.tend + k0, t1[q]);
      p.alive |= unsigned(_mm512_cmp_pd_mask(t0[q], t1[q], _CMP_LE_OQ)) << k0;
    }
    p.alive &= todo;
    // The outliers first, as the single queries test them, for every ray (they lie outside the
    // grid box).
    for (int i = 0; i < Packet<N>::kMailSlots; ++i) p.mailRef[i] = kSphereBit;  // no multi-cell reference's
    unsigned open = todo;
    if (g.outlierCount) open = testRefs(g.outliers, std::uint32_t(g.outlierCount), todo);
    p.alive &= open;
    if (g.empty) p.alive = 0;
    if (p.alive) top(g.distances + std::size_t((sign[0] < 0) | (sign[1] < 0) << 1 | (sign[2] < 0) << 2) * g.cellCount);
    return true;
  }
};

template <int N, bool kAny>
bool query(const View& g, const Rays& rays, Answers& out) {
  Packet<N> p;
  Walk<N, kAny> w{g, p, 0, {1, 2}, {1, 1, 1}};
  if (!w.run(rays)) return false;
  out.found = p.found & rays.todo;
  out.cells += p.cells;
  out.tests += p.tests;
  if constexpr (!kAny)
    for (unsigned m = out.found; m; m &= m - 1) {
      const int k = lowest(m);
      out.t[k] = p.t[k];
      out.u[k] = p.u[k];
      out.v[k] = p.v[k];
      out.ref[k] = p.ref[k];
    }
  return true;
}

}  // namespace

bool available() { return cpuHasAvx512(); }

bool intersect(const View& g, int width, const Rays& rays, Answers& out) {
  return width <= 8 ? query<8, false>(g, rays, out) : query<16, false>(g, rays, out);
}

bool occluded(const View& g, int width, const Rays& rays, Answers& out) {
  return width <= 8 ? query<8, true>(g, rays, out) : query<16, true>(g, rays, out);
}
#else
// Built without AVX-512 (another processor family): the caller's walk answers every packet.
bool available() { return false; }
bool intersect(const View&, int, const Rays&, Answers&) { return false; }
bool occluded(const View&, int, const Rays&, Answers&) { return false; }
#endif

}  // namespace raygrid::frustum
