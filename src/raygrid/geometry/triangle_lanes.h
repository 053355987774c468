// Möller–Trumbore on a vector of triangles, written once over a lane type (SSE2 pairs, AVX fours):
// the arithmetic of intersectTriangle (geometry/triangle.h), operation for operation, in each lane.
#pragma once

namespace raygrid {

// L supplies the vector type V and its operations: add, sub, mul, div, set1, load, zero, abs, andMask,
// the comparisons with SSE2's NaN rules (neq and the "not less" / "not greater" forms true on
// NaN, lt and gt false), movemask and store. It includes nothing else on purpose: the AVX
// instantiation lives in a file compiled for AVX, and an ordinary inline function shared with it
// could be emitted there with AVX instructions and picked by the linker for baseline code. The
// instantiations cannot collide, their lane types differing.
//
// Returns a bit mask (bit k: lane k) of the hits with t in (0, tmax) and, when any, stores their
// t, u, v. The lanes hold one ray's triangles (tmax then the same in every lane) or one triangle
// and a packet's rays (each its own tmax). IEEE double arithmetic is the same in a vector lane as
// in a scalar register, and C++ without -ffast-math contracts nothing (the AVX file adds
// -ffp-contract=off), so a lane hits exactly when the scalar test would return true, with the
// same t, u, v. What it saves is the scalar test's early exits, whose branches a ray missing most
// triangles cannot predict.
template <class L, class V>
inline int intersectTriangleLanes(V e1x, V e1y, V e1z, V e2x, V e2y, V e2z, V p0x, V p0y, V p0z, V ox, V oy, V oz, V dx,
                                  V dy, V dz, V tmax, double* t, double* u, double* v) {
  // pvec = cross(dir, e2), as Vec3's cross writes it.
  const V px = L::sub(L::mul(dy, e2z), L::mul(dz, e2y));
  const V py = L::sub(L::mul(dz, e2x), L::mul(dx, e2z));
  const V pz = L::sub(L::mul(dx, e2y), L::mul(dy, e2x));
  // dot(a, b) = (a.x b.x + a.y b.y) + a.z b.z, left to right.
  const V det = L::add(L::add(L::mul(e1x, px), L::mul(e1y, py)), L::mul(e1z, pz));
  const V invDet = L::div(L::set1(1.0), det);
  const V tx = L::sub(ox, p0x), ty = L::sub(oy, p0y), tz = L::sub(oz, p0z);
  const V uu = L::mul(L::add(L::add(L::mul(tx, px), L::mul(ty, py)), L::mul(tz, pz)), invDet);
  // qvec = cross(tvec, e1).
  const V qx = L::sub(L::mul(ty, e1z), L::mul(tz, e1y));
  const V qy = L::sub(L::mul(tz, e1x), L::mul(tx, e1z));
  const V qz = L::sub(L::mul(tx, e1y), L::mul(ty, e1x));
  const V vv = L::mul(L::add(L::add(L::mul(dx, qx), L::mul(dy, qy)), L::mul(dz, qz)), invDet);
  const V tt = L::mul(L::add(L::add(L::mul(e2x, qx), L::mul(e2y, qy)), L::mul(e2z, qz)), invDet);
  const V zero = L::zero(), one = L::set1(1.0);
  // The scalar test's conditions: det != 0 and finite; !(u < 0 || u > 1); !(v < 0 || u + v > 1);
  // 0 < t < tmax. The "not less" forms keep NaN behaving as in the scalar code.
  // A vector of lanes or a bit mask, as L's comparisons give.
  auto ok = L::andMask(L::neq(det, zero), L::lt(L::abs(det), L::set1(__builtin_inf())));
  ok = L::andMask(ok, L::andMask(L::nlt(uu, zero), L::ngt(uu, one)));
  ok = L::andMask(ok, L::andMask(L::nlt(vv, zero), L::ngt(L::add(uu, vv), one)));
  ok = L::andMask(ok, L::andMask(L::gt(tt, zero), L::lt(tt, tmax)));
  const int mask = L::movemask(ok);
  if (mask) {
    L::store(t, tt);
    L::store(u, uu);
    L::store(v, vv);
  }
  return mask;
}

// One triangle (p0, e1, e2: nine doubles) against the groups of rays set in `groups` (bit g: rays
// W·g to W·g + W − 1, W the lanes of V), the rays' components lane by lane in o and d (eight
// each), ray k with its own tmax[k]: a bit mask (bit k: ray k) of the hits, their t, u, v at [k].
template <class L, int W, class V>
inline int intersectTriangleRayLanes(const double* tri, const double (&o)[3][8], const double (&d)[3][8],
                                     unsigned groups, const double* tmax, double* t, double* u, double* v) {
  const V p0x = L::set1(tri[0]), p0y = L::set1(tri[1]), p0z = L::set1(tri[2]);
  const V e1x = L::set1(tri[3]), e1y = L::set1(tri[4]), e1z = L::set1(tri[5]);
  const V e2x = L::set1(tri[6]), e2y = L::set1(tri[7]), e2z = L::set1(tri[8]);
  int mask = 0;
  for (int g = 0; g < 8 / W; ++g) {
    if (!(groups >> g & 1)) continue;
    const int k = W * g;
    mask |= intersectTriangleLanes<L>(e1x, e1y, e1z, e2x, e2y, e2z, p0x, p0y, p0z, L::load(o[0] + k), L::load(o[1] + k),
                                      L::load(o[2] + k), L::load(d[0] + k), L::load(d[1] + k), L::load(d[2] + k),
                                      L::load(tmax + k), t + k, u + k, v + k)
            << k;
  }
  return mask;
}

}  // namespace raygrid
