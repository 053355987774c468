// Pinhole camera rays for up to sixteen image points at once, where the processor has AVX-512:
// the unit directions Camera::ray gives, bit for bit.
#pragma once

namespace raygrid {

// Compiled for AVX-512 in camera_lanes.cpp, so it includes nothing with inline functions (an
// AVX-512 copy of one could stand in for the baseline copy elsewhere): plain doubles in and out.

struct alignas(64) CameraLanes {
  static constexpr int kWidth = 16;
  double fx[kWidth], fy[kWidth];  // in: image points, in pixels
  double dir[3][kWidth];          // out: unit directions
};

// Whether cameraDirections runs in lanes here (AVX-512). Without it, it must not be called.
bool cameraLanesAvailable();

// For lanes [0, count): corner + stepX·fx + stepY·fy, times 1/√(its squared length), with
// Camera::ray's operations in its order.
void cameraDirections(const double* corner, const double* stepX, const double* stepY, int count, CameraLanes& lanes);

}  // namespace raygrid
