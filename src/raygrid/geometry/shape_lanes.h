// Round spheres and planes against up to 16 rays at once, where the processor has AVX-512: which
// rays meet them, exactly as the scalar tests answer.
#pragma once

namespace raygrid {

// Compiled for AVX-512 in shape_lanes.cpp, so it includes nothing with inline functions (an
// AVX-512 copy of one could stand in for the baseline copy elsewhere): plain doubles in and out.

// Up to 16 rays, coordinate by coordinate (the layout a vector loads), with their limits.
struct alignas(64) RayLanes {
  static constexpr int kWidth = 16;
  double o[3][kWidth];
  double d[3][kWidth];
  double tmax[kWidth];
};

// Whether the functions below run in lanes here (AVX-512). Without it they must not be called.
bool shapeLanesAvailable();

// The rays of `todo` that meet the round sphere (centre c, radius) on (0, tmax): exactly
// intersectSphere's answers, computed lane by lane with its operations.
unsigned roundSphereHits(double cx, double cy, double cz, double radius, const RayLanes& rays, unsigned todo);

// The rays of `todo` that meet the plane through p with unit normal n on (0, tmax): exactly
// intersectPlane's answers, computed lane by lane with its operations.
unsigned planeHits(double px, double py, double pz, double nx, double ny, double nz, const RayLanes& rays,
                   unsigned todo);

}  // namespace raygrid
