// Round spheres against up to 16 rays at once: which rays the exact test (intersectSphere) must
// still look at. Where the processor has AVX-512; elsewhere every ray is left to the exact test.
#pragma once

namespace raygrid {

// Compiled for AVX-512 in sphere_lanes.cpp, so it includes nothing with inline functions (an
// AVX-512 copy of one could stand in for the baseline copy elsewhere): plain doubles in and out.

// Up to 16 rays, coordinate by coordinate (the layout a vector loads).
struct alignas(64) RayLanes {
  static constexpr int kWidth = 16;
  double o[3][kWidth];
  double d[3][kWidth];
};

// Whether roundSphereMayHit runs in lanes here (AVX-512), rather than answering `todo` whole.
bool sphereLanesAvailable();

// The rays of `todo` whose line may meet the round sphere (centre c, radius): a ray left out is one
// intersectSphere misses, because its discriminant, computed here lane by lane with the same
// operations in the same order (no contraction), rounds to the same negative value. A ray kept
// is only a candidate: the exact test decides. Without AVX-512, `todo` itself.
unsigned roundSphereMayHit(double cx, double cy, double cz, double radius, const RayLanes& rays, unsigned todo);

}  // namespace raygrid
