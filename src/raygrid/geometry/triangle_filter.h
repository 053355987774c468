// A float copy of a block of four triangles and the AVX float filter that drops, eight at a time,
// only triangles the exact double test provably misses: the double test decides the rest.
#pragma once

#include <cstdint>

#include "raygrid/geometry/triangle_quad.h"

namespace raygrid {

// A TriangleQuad's four triangles rounded to float, lane by lane, with two bounds per lane rounded
// up: `edge`, the largest component magnitude of e1 and e2, and `reach`, that of p0 (+∞ where a
// triangle lies outside the range the filter's error bound holds for, so that it always passes).
struct alignas(16) TriangleQuadFloat {
  float e1[3][4], e2[3][4], p0[3][4];  // [axis][lane]
  float edge[4], reach[4];
};

// The ray as the filter reads it: rounded to float, with its largest direction component times
// the error constant (kFilterErrorScale) and its largest origin component, both rounded up.
// `use` is false for a ray outside the bound's range: the filter is then not to be asked.
struct FilterRay {
  float origin[3], dir[3];
  float errDir, originReach;
  bool use;
};

// The bound's constant: 128 float ulps of 1 (2⁻¹⁷), 2.4 times the 53.2 ulps the analysis gives
// (docs/grid.md, "Float filter"). Magnitudes up to kFilterRange, and an absolute floor
// kFilterErrorFloor for underflow in float.
constexpr float kFilterErrorScale = 0x1.0p-17f;
constexpr double kFilterRange = 0x1.0p30;
constexpr float kFilterErrorFloor = 0x1.0p-60f;

FilterRay makeFilterRay(const double origin[3], const double dir[3]);
void fillTriangleQuadFloat(const TriangleQuad& q, TriangleQuadFloat& f);

// The lanes of a (bits 0–3) and b (bits 4–7) whose triangle the double test
// (intersectTriangle, bit for bit intersectTriangleQuadAvx) might hit with t in (0, tmax): a
// cleared bit is a proven miss, a set bit is undecided. a and b may be the same block. Only where
// quadTestAvailable() and ray.use: compiled for AVX, in triangle_filter_avx.cpp.
int filterTriangleQuadsAvx(const TriangleQuadFloat& a, const TriangleQuadFloat& b, const FilterRay& ray, double tmax);

}  // namespace raygrid
