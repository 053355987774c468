// One triangle against the rays of a packet, the rays in the lanes (SSE2 two, AVX four at a time):
// the packet walk's leaf test, bit for bit intersectTriangle's answer for every ray.
#pragma once

namespace raygrid {

// Up to eight rays, each component lane by lane, as the packet kernels load them.
struct alignas(32) RayLanes8 {
  double o[3][8], d[3][8];
};

// Tests the triangle `tri` (p0, e1, e2: nine doubles, Triangle's layout) against the rays of the
// groups set in `groups` (bit g: rays 4g to 4g + 3), ray k with t in (0, tmax[k]): a bit mask (bit k:
// ray k) of the hits, and their t, u, v in t[k], u[k], v[k]. Bit for bit intersectTriangle's
// answers (triangle_lanes.h). Only where quadTestAvailable(): compiled for AVX, in
// triangle_avx.cpp; the SSE2 form is intersectTriangleRaysSse2 (triangle_pair.h).
int intersectTriangleRaysAvx(const double tri[9], const RayLanes8& rays, unsigned groups, const double tmax[8],
                             double t[8], double u[8], double v[8]);

}  // namespace raygrid
