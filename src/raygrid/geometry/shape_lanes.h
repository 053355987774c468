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

// A round sphere that transmits, as the crossing walk below reads it.
struct GlassSphere {
  double centre[3];
  double radius = 0;
  double offsetScale = 0;       // SphereShading::offsetScale: the ray offset's magnitude
  double transmission[3] = {};  // the material's, a crossing's attenuation (no texture)
};

// A shadow ray's walk across the transmissive surfaces in front of its light (Shader::traceShadow),
// for up to 16 rays at once, when those surfaces are `count` round untextured spheres and nothing
// else: nearest crossing first (ties to the earlier sphere), the weight times the sphere's
// transmission, the origin moved past the point (projected onto the sphere, offset along its
// normal), the limit kept at the same point of the light, at most `maxCrossings` crossings. The
// lanes of `todo` that reach the light; walks: how many nearest-hit tests the rays made; crossed:
// the lanes that met a sphere, with the weights that reach the light in `reaching` (the weights
// `weight` times the crossings' transmission; a lane that meets no sphere reaches it with its
// weight as it was, and `reaching` is not written for it, nor for any lane outside `crossed`).
// Each lane the scalar walk's operations, so the same bits.
unsigned crossGlassSpheres(const GlassSphere* spheres, int count, const RayLanes& rays, unsigned todo, int maxCrossings,
                           const double (*weight)[RayLanes::kWidth], double (*reaching)[RayLanes::kWidth],
                           unsigned& walks, unsigned& crossed);

}  // namespace raygrid
