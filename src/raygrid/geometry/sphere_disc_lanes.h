// intersectSphere's rejection of a round sphere, written once over a lane type: the discriminant
// of geometry/sphere.h, operation for operation, in each lane, for rays tested a vector at a time.
#pragma once

namespace raygrid {

// L supplies the vector type V and add, sub, mul, div, set1, zero and nlt (true on NaN, as SSE2's
// "not less"). It includes nothing else, for the reason triangle_lanes.h gives: its AVX-512
// instantiations live in files compiled for AVX-512, each with a lane type of its own.
//
// The lanes whose line may meet the sphere (centre c, radius r): a = d·d, b = o·d (o taken from
// the centre), perp = o - d(b/a), disc = r² - perp·perp, each dot product summed left to right as
// dot() sums it, so each lane's disc is the one intersectSphere computes for that ray. A lane
// left out has disc < 0, which intersectSphere answers with a miss whatever its limits; a lane
// kept (NaN included) is only a candidate for the exact test.
template <class L, class V>
inline auto roundSphereMayHitLanes(V ox, V oy, V oz, V dx, V dy, V dz, double cx, double cy, double cz, double r) {
  ox = L::sub(ox, L::set1(cx));
  oy = L::sub(oy, L::set1(cy));
  oz = L::sub(oz, L::set1(cz));
  const V a = L::add(L::add(L::mul(dx, dx), L::mul(dy, dy)), L::mul(dz, dz));
  const V b = L::add(L::add(L::mul(ox, dx), L::mul(oy, dy)), L::mul(oz, dz));
  const V q = L::div(b, a);
  const V px = L::sub(ox, L::mul(dx, q)), py = L::sub(oy, L::mul(dy, q)), pz = L::sub(oz, L::mul(dz, q));
  const V pp = L::add(L::add(L::mul(px, px), L::mul(py, py)), L::mul(pz, pz));
  return L::nlt(L::sub(L::set1(r * r), pp), L::zero());
}

}  // namespace raygrid
