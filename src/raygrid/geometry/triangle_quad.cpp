// The run-time choice of the quad test: AVX on processors that have it, the pairs otherwise.
#include "raygrid/geometry/triangle_quad.h"

#include <cstdlib>
#include <cstring>

namespace raygrid {

bool cpuHasAvx() {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  // libgcc's check covers the operating system's saving of the AVX registers (XCR0) too.
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx");
#else
  return false;
#endif
}

bool quadTestAvailable() {
  static const bool avx = cpuHasAvx();
  const char* forced = std::getenv("RAYGRID_SIMD");
  return avx && !(forced && std::strcmp(forced, "sse2") == 0);
}

}  // namespace raygrid
