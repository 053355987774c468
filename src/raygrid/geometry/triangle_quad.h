// Four Möller–Trumbore triangle tests at once, in AVX, from a block of four triangles stored lane
// by lane; used only where the processor has AVX (checked at run time), so any x86-64 runs raygrid.
#pragma once

#include <cstdint>

#include "raygrid/math/cpu_features.h"

namespace raygrid {

// Four triangles, each component in a row of four lanes: what a quad test loads with nine aligned
// loads, instead of gathering 36 values from four Triangles.
struct alignas(32) TriangleQuad {
  double e1[3][4], e2[3][4], p0[3][4];  // [axis][lane]
};

// The ray as the kernels read it.
struct QuadRay {
  double origin[3], dir[3];
};

// Tests the four triangles of q against the ray with t in (0, tmax): a bit mask (bit k: lane k) of
// the hits, and when any, their t, u, v. Bit for bit intersectTriangle's answers for each lane.
// Only to be called where quadTestAvailable(): compiled for AVX, in a file of its own.
int intersectTriangleQuadAvx(const TriangleQuad& q, const QuadRay& r, double tmax, double t[4], double u[4],
                             double v[4]);

// Whether grids are to use the quad test: cpuHasAvx(), unless the environment variable
// RAYGRID_SIMD is "sse2" (to measure or test the baseline on an AVX machine). Read at every call.
bool quadTestAvailable();

}  // namespace raygrid
