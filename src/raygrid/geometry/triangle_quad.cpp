// The run-time choice of the quad test: AVX on processors that have it, the pairs otherwise.
#include "raygrid/geometry/triangle_quad.h"

#include <cstdlib>
#include <cstring>

namespace raygrid {

bool quadTestAvailable() {
  static const bool avx = cpuHasAvx();
  const char* forced = std::getenv("RAYGRID_SIMD");
  return avx && !(forced && std::strcmp(forced, "sse2") == 0);
}

}  // namespace raygrid
