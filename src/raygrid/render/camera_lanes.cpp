// Compiled for AVX-512 (src/raygrid/CMakeLists.txt), called only where cameraLanesAvailable().
#include "raygrid/render/camera_lanes.h"

#ifdef __AVX512F__
#include "raygrid/math/avx512_intrinsics.h"
#include "raygrid/math/cpu_features.h"
#endif

namespace raygrid {

#ifdef __AVX512F__

bool cameraLanesAvailable() { return cpuHasAvx512(); }

void cameraDirections(const double* corner, const double* stepX, const double* stepY, int count, CameraLanes& lanes) {
  for (int k = 0; k < count; k += 8) {
    const __m512d fx = _mm512_load_pd(lanes.fx + k), fy = _mm512_load_pd(lanes.fy + k);
    __m512d d[3];
    for (int a = 0; a < 3; ++a)
      d[a] = _mm512_add_pd(_mm512_add_pd(_mm512_set1_pd(corner[a]), _mm512_mul_pd(_mm512_set1_pd(stepX[a]), fx)),
                           _mm512_mul_pd(_mm512_set1_pd(stepY[a]), fy));
    const __m512d squared =
        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(d[0], d[0]), _mm512_mul_pd(d[1], d[1])), _mm512_mul_pd(d[2], d[2]));
    const __m512d inv = _mm512_div_pd(_mm512_set1_pd(1.0), _mm512_sqrt_pd(squared));
    for (int a = 0; a < 3; ++a) _mm512_store_pd(lanes.dir[a] + k, _mm512_mul_pd(d[a], inv));
  }
}

#else  // not built for AVX-512 (another processor family): never called

bool cameraLanesAvailable() { return false; }
void cameraDirections(const double*, const double*, const double*, int, CameraLanes&) {}

#endif

}  // namespace raygrid
