// intersectSphere for a round sphere, written once over a lane type: the test of geometry/sphere.h,
// operation for operation, in each lane, for a packet's rays tested a vector at a time.
#pragma once

namespace raygrid {

// L supplies the vector type V and add, sub, mul, div, sqrt, neg, copySign (the first's magnitude
// with the second's sign), set1, zero, select (mask ? a : b), andMask, orMask and the comparisons
// neq, nlt (true on NaN, as SSE2's "not less"), eq, lt and gt (false on NaN). It includes nothing
// else, for the reason triangle_lanes.h gives: its AVX-512 instantiations live in files compiled
// for AVX-512, each with a lane type of its own.
//
// The lanes whose ray meets the round sphere (centre c, radius r) at t in (0, limit), with that
// t: a = d·d, b = o·d (o taken from the centre), perp = o - d(b/a), disc = r² - perp·perp, the
// nearer root c/q with q = -b - copysign(√(a·disc), b), the farther q/a, each dot product summed
// left to right as dot() sums it. IEEE arithmetic is the same in a lane as in a scalar register
// and nothing is contracted, so each lane answers as intersectSphere(s, ray, 0, limit, t) does,
// with the same t.
template <class L, class V>
inline auto roundSphereHitLanes(V ox, V oy, V oz, V dx, V dy, V dz, double cx, double cy, double cz, double r, V limit,
                                V& t) {
  ox = L::sub(ox, L::set1(cx));
  oy = L::sub(oy, L::set1(cy));
  oz = L::sub(oz, L::set1(cz));
  const V zero = L::zero(), r2 = L::set1(r * r);
  const V a = L::add(L::add(L::mul(dx, dx), L::mul(dy, dy)), L::mul(dz, dz));
  const V b = L::add(L::add(L::mul(ox, dx), L::mul(oy, dy)), L::mul(oz, dz));
  const V q0 = L::div(b, a);
  const V px = L::sub(ox, L::mul(dx, q0)), py = L::sub(oy, L::mul(dy, q0)), pz = L::sub(oz, L::mul(dz, q0));
  const V disc = L::sub(r2, L::add(L::add(L::mul(px, px), L::mul(py, py)), L::mul(pz, pz)));
  const V c = L::sub(L::add(L::add(L::mul(ox, ox), L::mul(oy, oy)), L::mul(oz, oz)), r2);
  // The scalar test returns at a == 0 and at disc < 0 (a NaN goes on, as here). From outside
  // (c > 0) going away (b > 0) it goes on, but q < 0 then makes both roots negative: no hit.
  // Where no lane is left (most rays, most spheres) the square root and the two divisions would
  // answer nothing. The masks are AVX-512's, integers.
  const auto leaving = L::andMask(L::gt(c, zero), L::gt(b, zero));
  const auto open = decltype(leaving)(L::andMask(L::neq(a, zero), L::nlt(disc, zero)) & ~leaving);
  if (!open) {
    t = zero;
    return open;
  }
  const V q = L::sub(L::neg(b), L::copySign(L::sqrt(L::mul(a, disc)), b));
  const auto qZero = L::eq(q, zero);
  const V t0 = L::select(qZero, zero, L::div(c, q)), t1 = L::select(qZero, zero, L::div(q, a));
  const auto swap = L::gt(t0, t1);
  const V lo = L::select(swap, t1, t0), hi = L::select(swap, t0, t1);
  const auto first = L::andMask(L::gt(lo, zero), L::lt(lo, limit));
  const auto second = L::andMask(L::gt(hi, zero), L::lt(hi, limit));
  t = L::select(first, lo, hi);
  return L::andMask(open, L::orMask(first, second));
}

}  // namespace raygrid
